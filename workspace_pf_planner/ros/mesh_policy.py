# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Which mesh files a marker may make the node load: scheme, place, size and triangles.

A marker names a file on the node's machine; without a policy any publisher could make the
node read any file or exhaust its memory with one huge mesh.
"""

import os
from typing import NamedTuple, Sequence, Tuple

from ..exceptions import InputError
from ..resources import resolve_uri

# Upper bounds of one mesh [count] and [bytes], the parameters' defaults.
MAX_TRIANGLES = 200000
MAX_MESH_FILE_SIZE = 20 * 1024 * 1024


class MeshLimits(NamedTuple):
    """What a marker may name as a mesh: size, triangles and where the file may lie.

    ``allowed_directories`` empty (the default) refuses ``file://`` meshes and takes
    ``package://`` meshes only from the ament index and the package paths; otherwise the
    mesh file (symbolic links resolved) of either scheme must lie below one of them.
    """

    max_file_size: int = MAX_MESH_FILE_SIZE  # [bytes]
    max_triangles: int = MAX_TRIANGLES  # [count], also bounds TRIANGLE_LIST markers
    allowed_directories: Tuple[str, ...] = ()


def _below(path: str, directory: str) -> bool:
    directory = os.path.realpath(os.path.expanduser(directory))
    return os.path.commonpath([path, directory]) == directory


def resolve_marker_mesh(uri: str, name: str, package_paths: Sequence[str] = (),
                        limits: MeshLimits = MeshLimits()) -> str:
    """Return the checked file of a marker's ``mesh_resource``.

    Raises:
        InputError: another scheme than ``package://`` / ``file://``, a ``..`` segment, a
            ``file://`` URI while no directories are allowed, a file outside the allowed
            directories, a missing file, or one larger than ``limits.max_file_size``.
    """
    if not uri.startswith(('package://', 'file://')):
        raise InputError(f'marker {name!r}: mesh_resource {uri!r} must be a package:// or '
                         f'file:// URI')
    if '..' in uri.split('://', 1)[1].split('/'):
        raise InputError(f'marker {name!r}: mesh_resource {uri!r} must not contain ..')
    if uri.startswith('file://') and not limits.allowed_directories:
        raise InputError(f'marker {name!r}: file:// mesh {uri!r} refused: no directories are '
                         f'allowed (set mesh_allowed_directories)')
    path = os.path.realpath(resolve_uri(uri, package_paths))
    if limits.allowed_directories and not any(_below(path, d)
                                              for d in limits.allowed_directories):
        raise InputError(f'marker {name!r}: mesh {uri!r} ({path}) is outside the allowed '
                         f'directories {list(limits.allowed_directories)}')
    try:
        size = os.path.getsize(path)
    except OSError as error:
        raise InputError(f'marker {name!r}: mesh {uri!r} cannot be read: {error}') from error
    if size > limits.max_file_size:
        raise InputError(f'marker {name!r}: mesh {uri!r} is {size} bytes; at most '
                         f'{limits.max_file_size} are accepted (mesh_max_file_size)')
    return path
