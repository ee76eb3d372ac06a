# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Obstacles of visualization_msgs/Marker messages, read as RViz draws the markers.

- ``CUBE``: ``scale`` is the full size; ``CUBE_LIST``: one box of ``scale`` per point.
- ``SPHERE``: ``scale`` holds diameters. A non-uniform scale (an ellipsoid) becomes the sphere
  of the largest half-axis, which contains the ellipsoid: the planner stays conservative.
  ``SPHERE_LIST``: one such sphere per point. ``POINTS``: one sphere of diameter
  ``max(scale.x, scale.y)`` per point (RViz ignores ``scale.z`` for points).
- ``CYLINDER``: ``scale.x`` and ``scale.y`` are diameters (the larger one is used, again
  containing the elliptic cylinder), ``scale.z`` the height along the local z axis.
- ``MESH_RESOURCE``: ``package://`` or ``file://`` resources only (``mesh_policy``), scaled by
  ``scale``.
- ``TRIANGLE_LIST``: ``points`` in threes, scaled by ``scale``, written once to a binary STL in
  a cache directory keyed by the content's hash, then used as a mesh obstacle.
- Points of list markers are in the marker's pose frame, like RViz draws them.

Obstacle names are ``ns/id`` and, for list markers, ``ns/id/k`` for the k-th point; these are
the names that ``influence_override_names`` refers to. Actions, lifetimes and frames are the
``obstacle_store``'s.
"""

import hashlib
import math
import os
import tempfile
from typing import List, Optional, Sequence, Tuple

import numpy as np
from visualization_msgs.msg import Marker

from ..exceptions import InputError
from ..collision.shapes import load_mesh, Obstacle
from .conversions import pose_to_matrix
from .mesh_policy import MeshLimits, resolve_marker_mesh

# Markers whose shapes are obstacles; everything else is refused with its type's name.
MARKER_TYPE_NAMES = {
    Marker.ARROW: 'ARROW', Marker.CUBE: 'CUBE', Marker.SPHERE: 'SPHERE',
    Marker.CYLINDER: 'CYLINDER', Marker.LINE_STRIP: 'LINE_STRIP', Marker.LINE_LIST: 'LINE_LIST',
    Marker.CUBE_LIST: 'CUBE_LIST', Marker.SPHERE_LIST: 'SPHERE_LIST', Marker.POINTS: 'POINTS',
    Marker.TEXT_VIEW_FACING: 'TEXT_VIEW_FACING', Marker.MESH_RESOURCE: 'MESH_RESOURCE',
    Marker.TRIANGLE_LIST: 'TRIANGLE_LIST',
}
OBSTACLE_MARKER_TYPES = (Marker.CUBE, Marker.SPHERE, Marker.CYLINDER, Marker.CUBE_LIST,
                         Marker.SPHERE_LIST, Marker.POINTS, Marker.MESH_RESOURCE,
                         Marker.TRIANGLE_LIST)
# Upper bounds that keep one message from exhausting the planner [count].
MAX_LIST_POINTS = 10000


def _scale(marker: Marker) -> Tuple[float, float, float]:
    s = marker.scale
    values = (float(s.x), float(s.y), float(s.z))
    return values


def _require_positive(name: str, what: str, values: Sequence[float]) -> None:
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise InputError(f'marker {name!r}: {what} must be positive and finite, got '
                         f'{list(values)}')


def _points(marker: Marker, name: str) -> np.ndarray:
    if len(marker.points) > MAX_LIST_POINTS:
        raise InputError(f'marker {name!r} has {len(marker.points)} points; at most '
                         f'{MAX_LIST_POINTS} are accepted')
    points = np.array([(p.x, p.y, p.z) for p in marker.points], dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(points)):
        raise InputError(f'marker {name!r} has non-finite points')
    return points


def marker_name(marker: Marker) -> str:
    """Return the obstacle name of a marker: ``ns/id``."""
    return f'{marker.ns}/{marker.id}'


def write_triangle_stl(vertices: np.ndarray, cache_dir: str) -> str:
    """Write triangles (3T, 3) as a binary STL named by their hash; returns the path.

    Equal triangle lists share one file, so a marker republished at a high rate costs one
    write (and one cached mesh load).
    """
    vertices = np.ascontiguousarray(vertices, dtype='<f4').reshape(-1, 3, 3)
    digest = hashlib.sha256(vertices.tobytes()).hexdigest()[:32]
    path = os.path.join(cache_dir, f'triangles_{digest}.stl')
    if os.path.isfile(path):
        return path
    e1 = vertices[:, 1] - vertices[:, 0]
    e2 = vertices[:, 2] - vertices[:, 0]
    normals = np.cross(e1, e2)
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(lengths > 0, normals / np.where(lengths > 0, lengths, 1.0), 0.0)
    record = np.dtype([('normal', '<f4', 3), ('v', '<f4', (3, 3)), ('attr', '<u2')])
    data = np.zeros(len(vertices), dtype=record)
    data['normal'] = normals
    data['v'] = vertices
    os.makedirs(cache_dir, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=cache_dir, suffix='.stl.tmp')
    with os.fdopen(fd, 'wb') as stream:
        stream.write(b'workspace_pf_planner TRIANGLE_LIST'.ljust(80, b' '))
        stream.write(np.uint32(len(vertices)).tobytes())
        stream.write(data.tobytes())
    os.replace(tmp, path)  # Atomic: a concurrent reader never sees half a file.
    return path


def marker_to_obstacles(marker: Marker, package_paths: Sequence[str] = (),
                        cache_dir: Optional[str] = None,
                        limits: MeshLimits = MeshLimits()) -> List[Obstacle]:
    """Return the obstacles a marker describes, posed in the marker's header frame.

    Args:
        marker: an ADD/MODIFY marker of one of ``OBSTACLE_MARKER_TYPES``.
        package_paths: directories for ``package://`` resources.
        cache_dir: where TRIANGLE_LIST meshes are written (default: a per-user temp dir).
        limits: bounds and allowed places of mesh resources.

    Raises:
        InputError: an unsupported type, bad scale, bad pose, bad points, or a mesh resource
            that cannot be used (ResourceError).
    """
    name = marker_name(marker)
    kind = marker.type
    if kind not in OBSTACLE_MARKER_TYPES:
        type_name = MARKER_TYPE_NAMES.get(kind, f'unknown type {kind}')
        raise InputError(f'marker {name!r}: type {type_name} is not an obstacle shape '
                         f'(supported: CUBE, SPHERE, CYLINDER, MESH_RESOURCE, TRIANGLE_LIST, '
                         f'CUBE_LIST, SPHERE_LIST, POINTS)')
    T_frame_marker = pose_to_matrix(marker.pose)
    sx, sy, sz = _scale(marker)
    if kind == Marker.CUBE:
        _require_positive(name, 'scale', (sx, sy, sz))
        return [Obstacle(name, 'box', T_frame_marker, size=(sx, sy, sz))]
    if kind == Marker.SPHERE:
        _require_positive(name, 'scale', (sx, sy, sz))
        return [Obstacle(name, 'sphere', T_frame_marker, radius=0.5 * max(sx, sy, sz))]
    if kind == Marker.CYLINDER:
        _require_positive(name, 'scale', (sx, sy, sz))
        return [Obstacle(name, 'cylinder', T_frame_marker, radius=0.5 * max(sx, sy),
                         length=sz)]
    if kind == Marker.MESH_RESOURCE:
        _require_positive(name, 'scale', (sx, sy, sz))
        path = resolve_marker_mesh(marker.mesh_resource, name, package_paths, limits)
        vertices, faces = load_mesh(path, (sx, sy, sz))  # Unreadable meshes fail now.
        if len(faces) > limits.max_triangles:
            raise InputError(f'marker {name!r}: mesh {marker.mesh_resource!r} has '
                             f'{len(faces)} triangles; at most {limits.max_triangles} are '
                             f'accepted (mesh_max_triangles)')
        return [Obstacle(name, 'mesh', T_frame_marker, mesh_path=path, mesh_scale=(sx, sy, sz))]
    points = _points(marker, name)
    if kind == Marker.TRIANGLE_LIST:
        if len(points) == 0 or len(points) % 3:
            raise InputError(f'marker {name!r}: a TRIANGLE_LIST needs a positive multiple of 3 '
                             f'points, got {len(points)}')
        if len(points) // 3 > limits.max_triangles:
            raise InputError(f'marker {name!r}: {len(points) // 3} triangles; at most '
                             f'{limits.max_triangles} are accepted (mesh_max_triangles)')
        _require_positive(name, 'scale', (sx, sy, sz))
        directory = cache_dir or os.path.join(tempfile.gettempdir(),
                                              f'workspace_pf_planner_{os.getuid()}')
        path = write_triangle_stl(points, directory)
        return [Obstacle(name, 'mesh', T_frame_marker, mesh_path=path,
                         mesh_scale=(sx, sy, sz))]
    if len(points) == 0:
        raise InputError(f'marker {name!r}: a {MARKER_TYPE_NAMES[kind]} without points')
    obstacles = []
    for k, p in enumerate(points):
        T = T_frame_marker.copy()
        T[:3, 3] = T_frame_marker[:3, :3] @ p + T_frame_marker[:3, 3]
        item = f'{name}/{k}'
        if kind == Marker.CUBE_LIST:
            _require_positive(name, 'scale', (sx, sy, sz))
            obstacles.append(Obstacle(item, 'box', T, size=(sx, sy, sz)))
        elif kind == Marker.SPHERE_LIST:
            _require_positive(name, 'scale', (sx, sy, sz))
            obstacles.append(Obstacle(item, 'sphere', T, radius=0.5 * max(sx, sy, sz)))
        else:  # POINTS
            _require_positive(name, 'scale.x and scale.y', (sx, sy))
            obstacles.append(Obstacle(item, 'sphere', T, radius=0.5 * max(sx, sy)))
    return obstacles


def place_obstacle(obstacle: Obstacle, T_world_frame: np.ndarray) -> Obstacle:
    """Return the obstacle moved from its marker frame into the planning frame."""
    return Obstacle(obstacle.name, obstacle.kind, T_world_frame @ obstacle.T_world_obstacle,
                    obstacle.size, obstacle.radius, obstacle.length, obstacle.mesh_path,
                    obstacle.mesh_scale)


def marker_content(marker: Marker) -> tuple:
    """Return the fields of a marker that make its obstacles (not stamp, colour, lifetime)."""
    p, o, s = marker.pose.position, marker.pose.orientation, marker.scale
    return (marker.type, marker.header.frame_id, p.x, p.y, p.z, o.x, o.y, o.z, o.w, s.x, s.y,
            s.z, marker.mesh_resource, tuple((q.x, q.y, q.z) for q in marker.points))


# Resolves a frame id to T_world_frame (4, 4); None while it cannot yet be known (no robot
