# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Obstacles and link elements as FCL geometry: primitives, meshes, convex hulls.

Every geometry is cached per shape: a mesh's BVH and hull are built once, whatever the
number of obstacles, poses and robot geometries that share them.
"""

from dataclasses import dataclass, field
import functools
import math
import os
from typing import Sequence, Tuple

import fcl
import numpy as np
import trimesh

from ..exceptions import InputError, ResourceError

OBSTACLE_KINDS = ('box', 'sphere', 'cylinder', 'mesh')


@dataclass(frozen=True)
class Obstacle:
    """An obstacle of the scene, posed in the planning (root link) frame."""

    name: str
    kind: str  # 'box' | 'sphere' | 'cylinder' | 'mesh'
    T_world_obstacle: np.ndarray = field(default_factory=lambda: np.eye(4))  # (4, 4)
    size: Tuple[float, float, float] = (0.0, 0.0, 0.0)  # box full extents [m]
    radius: float = 0.0  # sphere, cylinder [m]
    length: float = 0.0  # cylinder length along local z [m]
    mesh_path: str = ''  # mesh file, already resolved
    mesh_scale: Tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        """Reject shapes the planner cannot use, naming the obstacle."""
        if self.kind not in OBSTACLE_KINDS:
            raise InputError(f'obstacle {self.name!r}: unknown type {self.kind!r} '
                             f'(use one of {list(OBSTACLE_KINDS)})')
        T = np.asarray(self.T_world_obstacle, dtype=float)
        if T.shape != (4, 4) or not np.isfinite(T).all():
            raise InputError(f'obstacle {self.name!r}: pose must be a finite 4x4 transform')
        object.__setattr__(self, 'T_world_obstacle', T)
        if self.kind == 'box':
            _check_positive(self.name, 'size', self.size, 3)
        elif self.kind == 'sphere':
            _check_positive(self.name, 'radius', [self.radius], 1)
        elif self.kind == 'cylinder':
            _check_positive(self.name, 'radius and length', [self.radius, self.length], 2)
        else:
            _check_positive(self.name, 'scale', self.mesh_scale, 3)
            if not os.path.isfile(self.mesh_path):
                raise ResourceError(f'obstacle {self.name!r}: mesh file {self.mesh_path!r} '
                                    f'does not exist')


def _check_positive(name: str, what: str, values, count: int) -> None:
    values = list(values)
    if len(values) != count or not all(
            isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0
            for v in values):
        raise InputError(f'obstacle {name!r}: {what} must be {count} positive finite numbers, '
                         f'got {values}')


def shape_key(shape) -> tuple:
    """Return a link element's or obstacle's shape as the per-shape caches take it.

    (kind, size, radius, length, mesh_path, mesh_scale), hashable.
    """
    return (shape.kind, tuple(shape.size), shape.radius, shape.length, shape.mesh_path,
            tuple(shape.mesh_scale))


@functools.lru_cache(maxsize=128)
def load_mesh(path: str, scale: Tuple[float, float, float] = (1.0, 1.0, 1.0)
              ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the vertices (V, 3) and triangles (F, 3) of a mesh file (STL, DAE...), scaled.

    Raises:
        ResourceError: the file cannot be read or holds no triangles.
    """
    try:
        mesh = trimesh.load(path, force='mesh', process=False)
    except Exception as error:  # trimesh raises many kinds for unreadable files.
        raise ResourceError(f'cannot read mesh {path!r}: {error}') from error
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ResourceError(f'mesh {path!r} holds no triangles')
    vertices = np.asarray(mesh.vertices, dtype=float) * np.asarray(scale, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    vertices.setflags(write=False)
    faces.setflags(write=False)
    return vertices, faces


@functools.lru_cache(maxsize=128)
def load_convex_hull(path: str, scale: Tuple[float, float, float] = (1.0, 1.0, 1.0)
                     ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the vertices and triangles of the convex hull of a mesh file, scaled."""
    vertices, faces = load_mesh(path, scale)
    hull = trimesh.Trimesh(vertices, faces, process=False).convex_hull
    return np.asarray(hull.vertices, dtype=float), np.asarray(hull.faces, dtype=np.int64)


def _bvh(vertices: np.ndarray, faces: np.ndarray) -> fcl.BVHModel:
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(faces))
    model.addSubModel(vertices, faces)
    model.endModel()
    return model


def _convex(vertices: np.ndarray, faces: np.ndarray) -> fcl.Convex:
    flat = np.hstack([np.full((len(faces), 1), 3), faces]).ravel()
    return fcl.Convex(vertices, len(faces), flat)


def _primitive(kind: str, size=(), radius=0.0, length=0.0):
    if kind == 'box':
        return fcl.Box(*size)
    if kind == 'sphere':
        return fcl.Sphere(radius)
    if kind == 'cylinder':
        return fcl.Cylinder(radius, length)
    raise InputError(f'unknown primitive {kind!r}')


def _bounding_sphere(kind, size=(), radius=0.0, length=0.0, vertices=None):
    """Return the centre (in the shape frame) and radius of a sphere enclosing the shape."""
    if kind == 'box':
        return np.zeros(3), 0.5 * float(np.linalg.norm(size))
    if kind == 'sphere':
        return np.zeros(3), float(radius)
    if kind == 'cylinder':
        return np.zeros(3), float(math.hypot(radius, 0.5 * length))
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    centre = 0.5 * (low + high)
    return centre, float(np.linalg.norm(vertices - centre, axis=1).max())


@functools.lru_cache(maxsize=256)
def exact_geometry(kind, size, radius, length, mesh_path, mesh_scale):
    """Return a shape's exact FCL geometry and bounding sphere (centre in its frame, radius)."""
    if kind == 'mesh':
        vertices, faces = load_mesh(mesh_path, mesh_scale)
        centre, bound = _bounding_sphere('mesh', vertices=vertices)
        return _bvh(vertices, faces), centre, bound
    centre, bound = _bounding_sphere(kind, size, radius, length)
    return _primitive(kind, size, radius, length), centre, bound


@functools.lru_cache(maxsize=4096)
def obstacle_object(shape: tuple, pose: bytes):
    """Return an obstacle's FCL object and world bounding sphere, built once per shape and pose.

    ``shape`` is a ``shape_key``, ``pose`` T_world_obstacle's bytes. python-fcl keeps a few
    bytes of every CollisionObject it ever builds, and a node builds a world per goal from
    mostly the same obstacles; obstacle objects are never moved, so worlds share them.
    """
    T = np.frombuffer(pose).reshape(4, 4)
    geometry, centre, bound = exact_geometry(*shape)
    return (fcl.CollisionObject(geometry, fcl.Transform(T[:3, :3], T[:3, 3])),
            T[:3, :3] @ centre + T[:3, 3], bound)


def obstacle_bounds(obstacles: Sequence['Obstacle']) -> Tuple[np.ndarray, np.ndarray]:
    """Return the obstacles' world bounding spheres: centres (O, 3), radii (O,).

    As ``obstacle_object`` gives them, but analytic shapes in one pass and without their
    FCL objects (a cloud's thousands of boxes need one only for the few pairs the bounds
    leave to FCL).
    """
    centres = np.array([o.T_world_obstacle[:3, 3] for o in obstacles], float).reshape(-1, 3)
    radii = np.zeros(len(obstacles))
    kinds = np.array([o.kind for o in obstacles], dtype=object)
    boxes = np.flatnonzero(kinds == 'box')
    radii[boxes] = 0.5 * np.sqrt(np.square(
        np.array([obstacles[i].size for i in boxes], float).reshape(-1, 3)).sum(axis=1))
    for i in np.flatnonzero(kinds != 'box').tolist():
        item = obstacles[i]
        if item.kind == 'mesh':
            centres[i], radii[i] = obstacle_object(shape_key(item),
                                                   item.T_world_obstacle.tobytes())[1:]
        else:
            radii[i] = _bounding_sphere(item.kind, item.size, item.radius, item.length)[1]
    return centres, radii


@functools.lru_cache(maxsize=256)
def element_geometry(kind, size, radius, length, mesh_path, mesh_scale):
    """Return a link element's FCL geometries (convex hull, exact) and bounding sphere.

    Built once per shape: FCL objects may share a geometry, as a query only reads it.
    """
    exact, centre, bound = exact_geometry(kind, size, radius, length, mesh_path, mesh_scale)
    convex = _convex(*load_convex_hull(mesh_path, mesh_scale)) if kind == 'mesh' else exact
    return convex, exact, centre, bound


def element_triangles(kind, size=(), radius=0.0, length=0.0, mesh=None):
    """Return the vertices and triangles a sphere set must contain, and a radius margin.

    Meshes give their triangles and their convex hull's (the descent checks the hull, the
    validation the mesh); a cylinder is a 32-sided prism, so it gets the sagitta of one side
    as margin.
    """
    if kind == 'box':
        box = trimesh.creation.box(extents=size)
        return np.asarray(box.vertices), np.asarray(box.faces), 0.0
    if kind == 'cylinder':
        sections = 32
        cylinder = trimesh.creation.cylinder(radius=radius, height=length, sections=sections)
        margin = radius * (1.0 - math.cos(math.pi / sections))
        return np.asarray(cylinder.vertices), np.asarray(cylinder.faces), margin
    vertices, faces, hull_vertices, hull_faces = mesh
    return (np.vstack([vertices, hull_vertices]),
            np.vstack([faces, np.asarray(hull_faces) + len(vertices)]), 0.0)
