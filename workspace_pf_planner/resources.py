# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Resolve resources named by ``package://``, ``file://`` or plain paths, and read YAML files."""

import os
from typing import Optional, Sequence
from urllib.parse import unquote, urlparse

import yaml

from .exceptions import InputError, ResourceError


def _ament_package_share(package: str) -> Optional[str]:
    """Return the ament index share directory of ``package``, or None when it is not there."""
    try:
        from ament_index_python.packages import get_package_share_directory
        from ament_index_python.packages import PackageNotFoundError
    except ImportError:  # Plain-Python installs need not have the ament index.
        return None
    try:
        return get_package_share_directory(package)
    # OSError: AMENT_PREFIX_PATH is not set.
    except (PackageNotFoundError, ValueError, LookupError, OSError):
        return None


def resolve_uri(uri: str, package_paths: Sequence[str] = (),
                base_dir: Optional[str] = None) -> str:
    """Map a resource name from a URDF or a marker to an existing file path.

    Args:
        uri: ``package://pkg/rel/path``, ``file:///abs/path``, an absolute path, or a path
            relative to ``base_dir``.
        package_paths: directories searched for ``package://`` URIs after the ament index;
            each is either a directory holding package folders (a ``share/``) or a package
            folder itself.
        base_dir: directory that relative paths are relative to (the URDF's or scene's).

    Returns:
        The absolute path of an existing file.

    Raises:
        ResourceError: when the URI has another scheme or names no existing file.
    """
    parsed = urlparse(uri)
    if parsed.scheme == 'package':
        package, relative = parsed.netloc, unquote(parsed.path).lstrip('/')
        candidates = []
        share = _ament_package_share(package)
        if share is not None:
            candidates.append(os.path.join(share, relative))
        for directory in package_paths:
            directory = os.path.abspath(os.path.expanduser(str(directory)))
            candidates.append(os.path.join(directory, package, relative))
            if os.path.basename(directory.rstrip(os.sep)) == package:
                candidates.append(os.path.join(directory, relative))
        for candidate in candidates:
            if os.path.isfile(candidate):
                return candidate
        raise ResourceError(
            f'cannot resolve {uri!r}: package {package!r} is not in the ament index and not '
            f'under any package path ({list(package_paths) or "none given"}); pass the directory '
            f'that contains {package!r} as a package path')
    if parsed.scheme == 'file':
        path = unquote(parsed.path)
    elif parsed.scheme == '' or (len(parsed.scheme) == 1 and os.name == 'nt'):
        path = uri
        if not os.path.isabs(path) and base_dir is not None:
            path = os.path.join(base_dir, path)
    else:
        raise ResourceError(
            f'unsupported resource scheme {parsed.scheme!r} in {uri!r}: use package://, '
            f'file:// or a file path')
    path = os.path.abspath(os.path.expanduser(path))
    if not os.path.isfile(path):
        raise ResourceError(f'resource {uri!r} names no existing file ({path})')
    return path


def load_yaml_file(path: str, what: str, error: type = InputError):
    """Parse a YAML file; an unreadable file or bad YAML raises ``error`` naming ``what``.

    Args:
        path: the file.
        what: words for the file in messages, e.g. ``'scene file'``.
        error: the InputError subclass to raise.
    """
    try:
        with open(path, 'r', encoding='utf-8') as stream:
            return yaml.safe_load(stream)
    except OSError as cause:
        raise error(f'cannot read {what} {path!r}: {cause}') from cause
    except yaml.YAMLError as cause:
        raise error(f'{what} {path!r} is not valid YAML: {cause}') from cause
