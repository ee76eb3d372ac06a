# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Collision geometry with python-fcl: link and obstacle shapes, distances, collision checks.

Three versions of every link shape are kept: its convex hull (``fcl.Convex``), on which the
search checks contact; the exact triangle mesh (``fcl.BVHModel``), against which every
published path is validated; and a few dozen spheres fitted inside the hull
(``fitted_spheres``), on which the descent measures its repulsion and the collision checks
screen their pairs with compiled loops (``kernels``), asking FCL only where the spheres come
within their deviation of contact. Obstacles are always exact. For the distance bounds of
the certified motion checks, a staged broad phase keeps the FCL calls to the pairs that are
close: bounding spheres for all link-obstacle pairs, then, only where a query needs it (an
influence distance), the link's bounding sphere and then small spheres covering the link
mesh against the exact analytic shape of boxes, cylinders and spheres.
"""

import collections
from dataclasses import dataclass, field
import functools
import itertools
import math
import os
from typing import Callable, Dict, FrozenSet, List, NamedTuple, Optional, Sequence, Tuple

import fcl
import numpy as np
import trimesh

from . import kernels
from .exceptions import InputError, ResourceError
from .robot_model import RobotModel

OBSTACLE_KINDS = ('box', 'sphere', 'cylinder', 'mesh')


def quaternion_to_matrix(xyzw: Sequence[float]) -> np.ndarray:
    """Rotation matrix (3, 3) of a quaternion given as x, y, z, w; it must have a norm > 0."""
    x, y, z, w = (float(c) for c in xyzw)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not norm > 1e-9 or not math.isfinite(norm):
        raise InputError(f'orientation {list(xyzw)} is not a usable quaternion (norm {norm})')
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def pose_matrix(position: Sequence[float], orientation_xyzw: Sequence[float] = (0, 0, 0, 1)
                ) -> np.ndarray:
    """Homogeneous transform (4, 4) from a position and an x, y, z, w quaternion."""
    position = np.asarray(position, dtype=float).reshape(-1)
    if position.shape != (3,) or not np.all(np.isfinite(position)):
        raise InputError(f'position {position.tolist()} must be three finite numbers')
    T = np.eye(4)
    T[:3, :3] = quaternion_to_matrix(orientation_xyzw)
    T[:3, 3] = position
    return T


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
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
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


@functools.lru_cache(maxsize=128)
def load_mesh(path: str, scale: Tuple[float, float, float] = (1.0, 1.0, 1.0)
              ) -> Tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and triangles (F, 3) of a mesh file (STL, DAE, OBJ...), scaled.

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
    """Vertices and triangles of the convex hull of a mesh file, scaled."""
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
    """Centre (in the shape frame) and radius of a sphere enclosing the shape."""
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
def _exact_geometry(kind, size, radius, length, mesh_path, mesh_scale):
    """A shape's exact FCL geometry and bounding sphere (centre in its frame, radius).

    Shared by every pose of an obstacle shape and every robot geometry of a link element:
    a mesh's BVH is built once.
    """
    if kind == 'mesh':
        vertices, faces = load_mesh(mesh_path, mesh_scale)
        centre, bound = _bounding_sphere('mesh', vertices=vertices)
        return _bvh(vertices, faces), centre, bound
    centre, bound = _bounding_sphere(kind, size, radius, length)
    return _primitive(kind, size, radius, length), centre, bound


@functools.lru_cache(maxsize=4096)
def _obstacle_object(shape: tuple, pose: bytes):
    """An obstacle's FCL object and world bounding sphere, built once per shape and pose.

    ``shape`` is ``_exact_geometry``'s arguments, ``pose`` T_world_obstacle's bytes. A
    node builds a world per goal and per re-check from mostly the same obstacles, and
    python-fcl keeps 32 bytes of every CollisionObject it builds (200,000 built: +6.2 MB of
    resident memory). Obstacle objects are never moved, so worlds share them.
    """
    T = np.frombuffer(pose).reshape(4, 4)
    geometry, centre, bound = _exact_geometry(*shape)
    return fcl.CollisionObject(geometry, _fcl_transform(T)), T[:3, :3] @ centre + T[:3, 3], bound


def _fcl_transform(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(T[:3, :3], T[:3, 3])


# Largest radius of the spheres that cover each link element [m]: smaller is tighter and
# costs more spheres.
COVER_RADIUS = 0.04
_MAX_COVER_SPHERES = 32
# The verification's distance bounds are refined up to this [m]: farther pairs keep the
# cheaper bound, more than a conservative-advancement step needs.
_REFINE_WITHIN = 0.1
# The descent's spheres lie inside each link element's convex shape and reach within about
# this of its surface [m] (see fitted_spheres).
SPHERE_TOLERANCE = 0.01
# Where a mesh link's convex hull touches, the search's checks (exact=False) ask the exact
# mesh and count it as contact closer than this [m]: a margin over the verification's
# refusal distance (planner._MIN_VERIFIED_CLEARANCE), so search paths can be verified.
# Hull distances under it are replaced by the mesh's, which may be much larger.
MESH_SEARCH_MARGIN = 1e-3
# Obstacles farther than this beyond the robot's reach are never queried [m] (more than any
# influence distance, padding or refinement distance in use).
_CULL_MARGIN = 1.0


def _element_triangles(kind, size=(), radius=0.0, length=0.0, mesh=None):
    """Vertices and triangles whose surface a cover must contain, and a radius margin.

    Meshes give their triangles and their convex hull's (the descent checks the hull, the
    validation the mesh); a cylinder is a 32-sided prism, so its cover gets the sagitta of
    one side as margin.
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


@functools.lru_cache(maxsize=256)
def _element_geometry(kind, size, radius, length, mesh_path, mesh_scale):
    """A link element's FCL geometries (convex hull, exact) and bounding sphere, built once.

    The node builds a robot geometry again whenever a held joint moves; a mesh's BVH and
    hull (24 ms for the Panda's) depend on the element alone. FCL objects share them: a
    query only reads a geometry, and python-fcl holds the GIL through every call.
    """
    exact, centre, bound = _exact_geometry(kind, size, radius, length, mesh_path, mesh_scale)
    convex = _convex(*load_convex_hull(mesh_path, mesh_scale)) if kind == 'mesh' else exact
    return convex, exact, centre, bound


@functools.lru_cache(maxsize=256)
def _element_cover(kind, size, radius, length, mesh_path, mesh_scale):
    """Cover spheres (centres, radii) of one element in its own frame, computed once.

    A robot's geometry is built again for other held joint values and for the node's
    re-check thread; the covers (0.23 s for the Panda) depend on the element alone.
    """
    if kind == 'sphere':
        centres, radii = np.zeros((1, 3)), np.array([radius])
    else:
        mesh = None
        if kind == 'mesh':
            mesh = (*load_mesh(mesh_path, mesh_scale), *load_convex_hull(mesh_path, mesh_scale))
        vertices, faces, margin = _element_triangles(kind, size, radius, length, mesh)
        centres, radii = covering_spheres(vertices, faces, COVER_RADIUS, margin)
    centres.flags.writeable = False
    radii.flags.writeable = False
    return centres, radii


def covering_spheres(vertices: np.ndarray, faces: np.ndarray, max_radius: float,
                     margin: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """Spheres whose union contains every triangle of a mesh (its surface).

    Triangles are subdivided until no edge is longer than ``max_radius``; centres are chosen
    among triangle centroids by farthest-point sampling, each triangle belongs to its nearest
    centre, and a sphere's radius reaches the farthest vertex of its triangles (a triangle
    lies in the convex hull of its vertices, so inside the sphere).

    Returns:
        centres (S, 3) and radii (S,), in the mesh frame.
    """
    v, f = trimesh.remesh.subdivide_to_size(np.asarray(vertices, float),
                                            np.asarray(faces, dtype=np.int64),
                                            max_edge=max_radius, max_iter=30)
    triangles = v[f]  # (F, 3, 3)
    centroids = triangles.mean(axis=1)
    chosen = [int(np.argmin(np.linalg.norm(centroids - centroids.mean(axis=0), axis=1)))]
    nearest = np.linalg.norm(centroids - centroids[chosen[0]], axis=1)
    owner = np.zeros(len(centroids), dtype=int)
    while True:
        centres = centroids[chosen]
        reach = np.linalg.norm(triangles - centres[owner][:, None, :], axis=2).max(axis=1)
        radii = np.zeros(len(chosen))
        np.maximum.at(radii, owner, reach)
        if radii.max() <= max_radius or len(chosen) >= _MAX_COVER_SPHERES:
            return centres, radii + margin
        candidate = int(np.argmax(nearest))
        chosen.append(candidate)
        distance = np.linalg.norm(centroids - centroids[candidate], axis=1)
        closer = distance < nearest
        owner[closer] = len(chosen) - 1
        nearest = np.minimum(nearest, distance)


@functools.lru_cache(maxsize=256)
def _element_spheres(kind, size, radius, length, mesh_path, mesh_scale):
    """Spheres fitted to one element's convex shape (centres, radii, deviation), computed once.

    The descent measures its repulsion on these (``CollisionWorld.descent_proximities``);
    see ``fitted_spheres``. A mesh element gets spheres fitted to its convex hull, the shape
    the descent checks; a cylinder's deviation includes the sagitta of the prism fitted.
    """
    if kind == 'sphere':
        centres, radii, deviation = np.zeros((1, 3)), np.array([float(radius)]), 0.0
    else:
        if kind == 'mesh':
            vertices, faces = load_convex_hull(mesh_path, mesh_scale)
            margin = 0.0
        else:
            vertices, faces, margin = _element_triangles(kind, size, radius, length)
        centres, radii, deviation = fitted_spheres(vertices, faces, SPHERE_TOLERANCE)
        deviation += margin
    centres.flags.writeable = False
    radii.flags.writeable = False
    return centres, radii, deviation


def _shape_key(element) -> tuple:
    """A link element's shape as the per-shape caches take it (kind, size, radius, ...)."""
    return (element.kind, tuple(element.size), element.radius, element.length,
            element.mesh_path, tuple(element.mesh_scale))


def _sharp_edge_points(hull: trimesh.Trimesh, spacing: float) -> np.ndarray:
    """Points ``spacing`` apart along the hull's edges sharper than 20° (box edges...).

    Inscribed spheres reach edges and corners worst; random surface samples seldom fall there.
    """
    sharp = hull.face_adjacency_angles > np.radians(20.0)
    ends = hull.vertices[hull.face_adjacency_edges[sharp]]  # (K, 2, 3)
    if not len(ends):
        return np.zeros((0, 3))
    steps = np.maximum(np.ceil(_norms(ends[:, 1] - ends[:, 0]) / spacing).astype(int), 1)
    fractions = np.concatenate([np.arange(k + 1) / k for k in steps])
    starts = np.repeat(ends[:, 0], steps + 1, axis=0)
    return starts + fractions[:, None] * np.repeat(ends[:, 1] - ends[:, 0], steps + 1, axis=0)


def fitted_spheres(vertices: np.ndarray, faces: np.ndarray, tolerance: float,
                   samples: int = 1000, seed: int = 0) -> Tuple[np.ndarray, np.ndarray, float]:
    """Few spheres inside a convex shape whose union reaches within ``tolerance`` of its surface.

    Candidates are spheres tangent to the surface from inside at sampled surface points (the
    largest that stays inside, and a half and a quarter of it, for edges); a greedy set cover
    picks candidates until every sample (and every vertex and sharp edge) is within the
    tolerance of a chosen sphere. The union lies inside the shape, so a distance measured on
    the spheres is never less than the shape's, and at most about the deviation more
    (CHOMP's and cuRobo's robot model, fitted here at load time).

    Returns:
        centres (S, 3), radii (S,), and the deviation [m]: how far a point of the surface
        lies outside the union, at most, over a second, denser sample set (about the
        tolerance). A distance measured on the spheres minus the deviation is a lower bound
        of the shape's at those samples (between them it may be up to ~1.5 mm less).
    """
    hull = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces, dtype=np.int64),
                           process=True).convex_hull
    normals = hull.face_normals
    offsets = np.einsum('ij,ij->i', normals, hull.vertices[hull.faces[:, 0]])
    targets, _ = trimesh.sample.sample_surface(hull, samples, seed=seed)
    targets = np.vstack([targets, hull.vertices, _sharp_edge_points(hull, tolerance)])
    points, face = trimesh.sample.sample_surface(hull, samples, seed=seed + 1)
    inward = -normals[face]
    # The sphere tangent at p with centre p + r·inward stays inside every face plane
    # n·x <= b while r (1 - n·normal_p) <= b - n·p.
    slack = offsets[None, :] - points @ normals.T
    cosine = -inward @ normals.T
    with np.errstate(divide='ignore', invalid='ignore'):
        limits = np.where(cosine < 1.0 - 1e-9, slack / (1.0 - cosine), np.inf)
    largest = np.minimum(limits.min(axis=1), 0.5 * float(np.min(hull.extents)))
    scales = np.array([1.0, 0.5, 0.25])
    r = (scales[:, None] * largest[None, :]).reshape(-1)
    centres = np.tile(points, (len(scales), 1)) + np.tile(inward, (len(scales), 1)) * r[:, None]
    radii = r
    # |t - c| <= r + tolerance, squared and expanded: matrix products, no (C, T, 3); in
    # chunks of candidates, as a (C, T) float temporary would grow the heap for good.
    covers = np.empty((len(centres), len(targets)), dtype=bool)
    target_squares = np.square(targets).sum(axis=1)[None, :]
    for begin in range(0, len(centres), 256):
        chunk = slice(begin, begin + 256)
        squared = target_squares - 2.0 * centres[chunk] @ targets.T + \
            np.square(centres[chunk]).sum(axis=1)[:, None]
        covers[chunk] = squared <= np.square(radii[chunk] + tolerance)[:, None]
    counts = covers.sum(axis=1)
    uncovered = np.ones(len(targets), dtype=bool)
    chosen = []
    while uncovered.any() and counts.max() > 0:
        best = int(np.argmax(counts))
        chosen.append(best)
        newly = covers[best] & uncovered
        counts -= covers[:, newly].sum(axis=1)
        uncovered &= ~newly
    centres, radii = centres[chosen], radii[chosen]
    check, _ = trimesh.sample.sample_surface(hull, 4 * samples, seed=seed + 2)
    check = np.vstack([check, hull.vertices, _sharp_edge_points(hull, 0.25 * tolerance)])
    outside = (_norms(check[:, None, :] - centres[None]) - radii[None]).min(axis=1)
    # Measured on samples: between them the surface can lie farther out (100,000 samples of
    # the Panda's hulls found up to 1.5 mm more than these 4,000). The search's checks and
    # the descent may err by that much (every returned path is verified); the exact check
    # does not use the fitted spheres (CollisionWorld.in_collision). A 3 mm margin here cost
    # the descent a third more per iteration (FCL verdicts 0 -> 0.14 per step).
    return centres, radii, max(float(outside.max()), 0.0)


def _norms(vectors: np.ndarray) -> np.ndarray:
    """Euclidean norms over the last axis of length 3 (faster than np.linalg.norm there)."""
    return np.sqrt(np.square(vectors[..., 0]) + np.square(vectors[..., 1])
                   + np.square(vectors[..., 2]))


def _frame_arrays(R: np.ndarray, t: np.ndarray):
    """(3, 3B) and (B, 3) arrays such that ``(p @ A).reshape(-1, B, 3) - b`` is p in each frame.

    One matrix product then transforms all points into all obstacle frames.
    """
    return R.transpose(1, 0, 2).reshape(3, -1), np.einsum('bk,bkj->bj', t, R)


def signed_distances_to_obstacles(points: np.ndarray, shapes) -> np.ndarray:
    """Signed distances (M, O) from points (M, 3) to analytic obstacle shapes.

    ``shapes`` is the tuple built by ``CollisionWorld``: boxes and cylinders in their frames,
    spheres, and mesh obstacles as their bounding spheres (a lower bound).
    """
    count, boxes, cylinders, spheres = shapes
    out = np.empty((len(points), count))
    if len(boxes[0]):
        index, A, b, half = boxes
        q = np.abs((points @ A).reshape(len(points), -1, 3) - b) - half
        # Component-wise: numpy reductions over a length-3 axis are slow.
        qx, qy, qz = q[..., 0], q[..., 1], q[..., 2]
        outside = np.sqrt(np.square(np.maximum(qx, 0.0)) + np.square(np.maximum(qy, 0.0))
                          + np.square(np.maximum(qz, 0.0)))
        out[:, index] = outside + np.minimum(np.maximum(np.maximum(qx, qy), qz), 0.0)
    if len(cylinders[0]):
        index, A, b, radius, half = cylinders
        local = (points @ A).reshape(len(points), -1, 3) - b
        radial = np.hypot(local[..., 0], local[..., 1]) - radius
        axial = np.abs(local[..., 2]) - half
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        out[:, index] = outside + np.minimum(np.maximum(radial, axial), 0.0)
    if len(spheres[0]):
        index, centre, radius = spheres
        diff = points[:, None, :] - centre[None]
        out[:, index] = np.sqrt(np.square(diff[..., 0]) + np.square(diff[..., 1])
                                + np.square(diff[..., 2])) - radius
    return out


class Proximity(NamedTuple):
    """The nearest points of one link and one obstacle (or another link)."""

    link: int  # index into RobotModel.link_names
    other: int  # obstacle index, or the other link's index for self-proximity
    distance: float  # [m]; negative when penetrating (depth where FCL gives one)
    p_world_link: np.ndarray  # (3,) nearest point on the link
    p_world_other: np.ndarray  # (3,) nearest point on the obstacle / other link
    penetrating: bool


class SphereProximities(NamedTuple):
    """Nearest points of links and obstacles (or other links), one row per pair, as arrays."""

    link: np.ndarray  # (P,) indices into RobotModel.link_names
    other: np.ndarray  # (P,) obstacle indices, or the other links' for self-proximity
    distance: np.ndarray  # (P,) [m]; <= 0 in contact
    p_world_link: np.ndarray  # (P, 3) nearest points on the links
    p_world_other: np.ndarray  # (P, 3) nearest points on the obstacles / other links
    direction: np.ndarray  # (P, 3) ∇ρ: unit vectors from the other point toward the link's


_EMPTY_INDICES = np.zeros(0, dtype=np.int64)
_EMPTY_INDICES.flags.writeable = False
NO_PROXIMITIES = SphereProximities(_EMPTY_INDICES, _EMPTY_INDICES, np.zeros(0), np.zeros((0, 3)),
                                   np.zeros((0, 3)), np.zeros((0, 3)))


def away(p_robot: np.ndarray, p_other: np.ndarray, fallback_origin: np.ndarray) -> np.ndarray:
    """∇ρ: the unit vector from the obstacle point toward the robot point.

    In contact both points coincide; the direction from the obstacle point toward the link
    origin is then the best guess of "out".
    """
    direction = p_robot - p_other
    norm = np.linalg.norm(direction)
    if norm < 1e-9:
        direction = fallback_origin - p_other
        norm = np.linalg.norm(direction)
        if norm < 1e-9:
            return np.array([0.0, 0.0, 1.0])
    return direction / norm


class _Element(NamedTuple):
    link: int
    T_link_geometry: np.ndarray
    convex: fcl.CollisionObject
    exact: fcl.CollisionObject
    centre_link: np.ndarray  # bounding-sphere centre in the link frame (3,)
    radius: float


def _signed_distance(a: fcl.CollisionObject, b: fcl.CollisionObject, b_is_mesh: bool = False):
    """Distance and nearest points (world frame, a's then b's); negative when penetrating.

    The unsigned query comes first: python-fcl's signed query is wrong for separated
    point-like shapes (it reports a box corner instead of the face). With a mesh second, FCL
    returns the nearest points swapped, so a mesh is always passed first. FCL's GJK can stop
    early and overestimate separated distances by a few per cent (seen: 0.556 m for 0.538 m
    between two boxes): callers that need a safe bound scale it (see Planner.motion_valid).
    """
    if b_is_mesh:
        distance, p_b, p_a, penetrating = _signed_distance(b, a)
        return distance, p_a, p_b, penetrating
    request = fcl.DistanceRequest(enable_nearest_points=True)
    result = fcl.DistanceResult()
    distance = fcl.distance(a, b, request, result)
    if distance > 0.0:
        points = result.nearest_points
        return distance, np.array(points[0]), np.array(points[1]), False
    request = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
    result = fcl.DistanceResult()
    distance = fcl.distance(a, b, request, result)
    points = result.nearest_points
    if distance < 0.0 and distance != -1.0:
        # Signed distance from GJK/EPA (convex shapes): a real penetration depth.
        return distance, np.array(points[0]), np.array(points[1]), True
    # Meshes report -1 (or 0) in contact: get a contact and its depth from collide.
    request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
    result = fcl.CollisionResult()
    fcl.collide(a, b, request, result)
    if result.contacts:
        contact = result.contacts[0]
        depth = float(contact.penetration_depth)
        depth = depth if math.isfinite(depth) and depth > 1e-12 else 1e-9
        pos = np.array(contact.pos)
        return -depth, pos, pos, True
    return -1e-9, np.array(points[0]), np.array(points[1]), True


def _distance_mesh_deciding(hull_a, hull_b, meshes: Optional[Callable[[], tuple]]
                            ) -> float:
    """FCL distance of two convex hulls, or of the exact meshes where the hulls nearly touch.

    ``meshes`` (None when no mesh element is involved) returns the two exact objects, placed
    only when asked: the hull distance is under MESH_SEARCH_MARGIN; the meshes' distance
    may then be much larger.
    """
    distance = fcl.distance(hull_a, hull_b, fcl.DistanceRequest(), fcl.DistanceResult())
    if distance <= MESH_SEARCH_MARGIN and meshes is not None:
        distance = fcl.distance(*meshes(), fcl.DistanceRequest(), fcl.DistanceResult())
    return distance


def _closest_on_box(T: np.ndarray, half: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The point of a solid box (pose T, half extents) nearest to ``point``."""
    local = T[:3, :3].T @ (point - T[:3, 3])
    return T[:3, :3] @ np.clip(local, -half, half) + T[:3, 3]


def _refine_box_box(T_a, half_a, T_b, half_b, p_a, p_b):
    """Polish FCL's nearest points of two separated boxes by alternating projections.

    FCL's GJK stops early on boxes with parallel faces (0.556 m reported for 0.538 m);
    projecting each point onto the other box in turn converges to the true nearest pair of
    two convex sets, from below FCL's answer.
    """
    for _ in range(50):
        new_a = _closest_on_box(T_a, half_a, p_b)
        new_b = _closest_on_box(T_b, half_b, new_a)
        moved = float(np.abs(new_a - p_a).max() + np.abs(new_b - p_b).max())
        p_a, p_b = new_a, new_b
        if moved < 1e-12:
            break
    return float(np.linalg.norm(p_a - p_b)), p_a, p_b


def _sphere_sphere(centre_a, radius_a, centre_b, radius_b):
    """Analytic distance and nearest points of two spheres (FCL hangs on equal centres)."""
    offset = centre_a - centre_b
    norm = float(np.linalg.norm(offset))
    direction = offset / norm if norm > 1e-12 else np.array([0.0, 0.0, 1.0])
    distance = norm - radius_a - radius_b
    return (distance, centre_a - radius_a * direction, centre_b + radius_b * direction,
            distance <= 0.0)


def link_levers(model: RobotModel, link_radii: np.ndarray) -> np.ndarray:
    """Per planned joint and link (n, L), a bound of the link geometry's distance to the axis.

    In metres, 0 when the joint does not move the link. A link's points then move at most
    |Δq| · (its column) along a straight joint motion. Prismatic joints move every point by
    exactly the joint change: their lever is 1.
    """
    distance, moves = model.chain_offsets()
    levers = np.where(moves, distance + link_radii[None, :], 0.0)
    for k in range(model.dof):
        if model.is_prismatic(model.joint_names[k]):
            levers[k] = moves[k].astype(float)
    return levers


def pair_joints(model: RobotModel, levers_a: np.ndarray, levers_b: np.ndarray) -> np.ndarray:
    """(P, n): 1 for the joints that can change the distance of each element pair.

    A joint that moves both elements through one URDF joint carries them together; a mimic
    joint (several URDF joints) may not.
    """
    together = (levers_a.T > 0.0) & (levers_b.T > 0.0) & ~model.drives_several_joints()[None]
    return (((levers_a.T > 0.0) | (levers_b.T > 0.0)) & ~together).astype(float)


class DistanceMemo:
    """Distances measured at earlier configurations, as bounds of the same distances now.

    A distance d measured at q0 changes by at most Σ_k |q_k - q0_k| · rate_k along the
    straight motion from q0 to q (rate_k bounds how fast joint k closes it over all
    configurations), so d(q) ≥ d(q0) - |q - q0| · rate. A descent moves little per step:
    a pair measured beyond a query's cutoff stays beyond it for several steps, and its FCL
    call is saved (70 % of the repulsion's self-pair calls on MotionBenchMaker measured
    beyond the influence distance).
    """

    def __init__(self, rates: np.ndarray):
        """``rates`` (M, n): per entry, the bound of each joint's closing speed [m/rad]."""
        self.rates = rates
        self.distance = np.full(len(rates), -np.inf)
        self.q = np.zeros(rates.shape)

    def beyond(self, q: np.ndarray, entries: np.ndarray, cutoff) -> np.ndarray:
        """Mask over ``entries``: True where the remembered bound at ``q`` is ≥ ``cutoff``."""
        return self.bounds(np.asarray(q, float)[None], entries)[0] >= cutoff

    def bounds(self, configurations: np.ndarray, entries: np.ndarray) -> np.ndarray:
        """What the remembered ``entries`` (m,) bound at configurations (K, n): (K, m) [m]."""
        travel = np.abs(configurations[:, None, :] - self.q[entries][None]) * \
            self.rates[entries][None]
        return self.distance[entries][None] - travel.sum(axis=2)

    def store(self, q: np.ndarray, entry: int, distance: float) -> None:
        """Remember ``distance`` of ``entry`` measured at ``q``."""
        self.distance[entry] = distance
        self.q[entry] = q


class RobotGeometry:
    """The collision shapes of a robot model and its checked self-collision pairs.

    Built once per model (meshes loaded, hulls computed, always-touching pairs sampled) and
    shared by the CollisionWorlds of that model. Not thread-safe: its FCL objects are posed in
    place, so each planning thread needs its own.
    """

    def __init__(self, model: RobotModel, disabled_pairs: Sequence[Tuple[str, str]] = (),
                 self_collision: bool = True, sample_always_colliding: int = 100,
                 seed: int = 0, checked_pairs: Optional[Sequence[Tuple[int, int]]] = None):
        """Load link shapes and choose the self-collision pairs.

        Args:
            model: the robot.
            disabled_pairs: link pairs never checked against each other (an SRDF's
                ``disable_collisions``); links with at most one moving joint between them and
                pairs in contact in every one of ``sample_always_colliding`` random
                configurations are not checked either.
            self_collision: check and repel link-link contacts.
            sample_always_colliding: random configurations used to find always-touching pairs.
            seed: seed of that sampling.
            checked_pairs: the link-index pairs to check, as an earlier geometry of this
                robot chose them (its ``self_pairs``); given, nothing is sampled.
        """
        self.model = model
        self.elements = self._link_elements(model)
        # Mesh elements are checked on their convex hulls first; where a hull touches, the
        # exact mesh decides (a non-convex link's hull can touch while the link does not).
        self.is_mesh = np.array([element.kind == 'mesh' for element in
                                 model.collision_elements], dtype=bool)
        self.element_links = np.array([e.link for e in self.elements], dtype=int)
        self.element_centres = np.array([e.centre_link for e in self.elements]).reshape(-1, 3)
        self.element_radii = np.array([e.radius for e in self.elements])
        self._T_link_geometry = np.array([e.T_link_geometry for e in self.elements]).reshape(
            -1, 4, 4)
        self._build_covers(model)
        self._posed_key = None
        self._T_links = None
        self._element_batch = None
        # Elements get their FCL transform only when a query needs them at this pose.
        self._stamp = 0
        self._posed_stamp = {True: [-1] * len(self.elements), False: [-1] * len(self.elements)}
        # Contiguous rotations and translations of the elements at the current pose, made
        # when FCL first needs one: setRotation/setTranslation from contiguous arrays cost
        # half of setTransform(fcl.Transform(R, t)) from slices, with the same result.
        self._frames_stamp = -1
        self.self_collision = self_collision
        if not self_collision:
            pairs = []
        elif checked_pairs is not None:
            pairs = [(int(a), int(b)) for a, b in checked_pairs]
        else:
            pairs = self._self_collision_pairs(disabled_pairs, sample_always_colliding, seed)
        # Element pairs (i, j) of the checked link pairs, as two index arrays.
        self.self_pairs = tuple(pairs)
        element_pairs = [(i, j) for a, b in pairs
                         for i in np.nonzero(self.element_links == a)[0]
                         for j in np.nonzero(self.element_links == b)[0]]
        self._self_i = np.array([p[0] for p in element_pairs], dtype=int)
        self._self_j = np.array([p[1] for p in element_pairs], dtype=int)
        # How fast each planned joint moves each link's and element's points, over all
        # configurations (n, L) and (n, E), and the joints that change each checked pair's
        # distance (P, n).
        self.link_levers = link_levers(model, self.link_bounding_radii())
        self.element_levers = self.link_levers[:, self.element_links]
        i, j = self._self_i, self._self_j
        self.pair_joints = pair_joints(model, self.element_levers[:, i],
                                       self.element_levers[:, j])
        self._pair_memo = DistanceMemo(
            self.pair_joints * (self.element_levers[:, i] + self.element_levers[:, j]).T)
        self._build_fitted_spheres(model)

    def _build_covers(self, model: RobotModel) -> None:
        """Cover every element's surface with small spheres (in the link frame).

        Sphere distances give tight, vectorized lower bounds of link-obstacle and link-link
        distances: FCL is asked only about pairs whose bound is small.
        """
        (self.cover_links, self.cover_centres, self.cover_radii, self.cover_starts,
         self.cover_counts) = self._spheres_in_link_frames(model, _element_cover)

    def _build_fitted_spheres(self, model: RobotModel) -> None:
        """The descent's spheres of every element, in the link frame (``fitted_spheres``).

        An element's spheres are consecutive: ``sphere_starts``, ``sphere_counts``; each has
        its link (``sphere_links``), centre (``sphere_local``) and radius; each element its
        deviation (``sphere_deviation``).
        """
        (self.sphere_links, self.sphere_local, self.sphere_radii, self.sphere_starts,
         self.sphere_counts) = self._spheres_in_link_frames(
            model, lambda *shape: _element_spheres(*shape)[:2])
        self.sphere_deviation = np.array(
            [_element_spheres(*_shape_key(element))[2] for element in model.collision_elements],
            float)

    def _spheres_in_link_frames(self, model: RobotModel, spheres_of):
        """Every element's spheres in its link's frame, element after element.

        ``spheres_of(*shape)`` gives an element's (centres, radii) in its own frame (a cached
        function of ``_shape_key``). Returns per sphere its link (S,), centre (S, 3) and radius
        (S,), and per element where its spheres start (E,) and how many there are (E,).
        """
        links, local, radii = [], [], []
        for e, element in enumerate(model.collision_elements):
            T = element.T_link_geometry
            centres, r = spheres_of(*_shape_key(element))
            local.append(centres @ T[:3, :3].T + T[:3, 3])
            radii.append(r)
            links.append(np.full(len(r), self.elements[e].link))
        counts = np.array([len(r) for r in radii], dtype=int)
        return (np.concatenate(links) if links else np.zeros(0, dtype=int),
                np.vstack(local) if local else np.zeros((0, 3)),
                np.concatenate(radii) if radii else np.zeros(0),
                np.cumsum(counts) - counts, counts)

    @staticmethod
    def _link_elements(model: RobotModel) -> List[_Element]:
        elements = []
        for element in model.collision_elements:
            convex, exact, centre, radius = _element_geometry(*_shape_key(element))
            T = element.T_link_geometry
            # Objects of its own (they are posed in place), sharing the cached geometry.
            elements.append(_Element(
                model.link_index(element.link), T, fcl.CollisionObject(convex),
                fcl.CollisionObject(exact), T[:3, :3] @ centre + T[:3, 3], radius))
        return elements

    def _self_collision_pairs(self, disabled_pairs, samples, seed):
        model = self.model
        links = sorted(set(self.element_links.tolist()))
        disabled = {frozenset(p) for p in disabled_pairs}
        candidates = []
        for a, b in itertools.combinations(links, 2):
            name_a, name_b = model.link_names[a], model.link_names[b]
            if frozenset((name_a, name_b)) in disabled:
                continue
            if model.moving_joints_between(name_a, name_b) <= 1:
                continue  # Adjacent or rigidly attached: their shapes meet by design.
            candidates.append((a, b))
        if not candidates or samples <= 0:
            return candidates
        rng = np.random.default_rng(seed)
        low, high = model.sampling_bounds()
        contacts = dict.fromkeys(candidates, 0)
        for _ in range(samples):
            self.pose(rng.uniform(low, high))
            for pair in candidates:
                if self._links_collide(*pair, exact=True):
                    contacts[pair] += 1
        return [pair for pair in candidates if contacts[pair] < samples]

    def pose(self, q: np.ndarray, T_links: Optional[np.ndarray] = None,
             batch: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> np.ndarray:
        """Make ``q`` the pose of later queries; returns T_world_link (L, 4, 4).

        Only the link transforms are computed here; an element's FCL object is moved when a
        query first needs it (``shape``), so elements culled by the broad phase cost nothing.
        ``T_links``, when given, are this q's link poses from a batched FK, and ``batch`` its
        element poses and sphere centres from ``element_poses``.
        """
        key = np.asarray(q, float).tobytes()
        if key != self._posed_key:
            self._T_links = self.model.link_pose_array(q) if T_links is None else T_links
            # The element poses, when not given, are computed when first needed
            # (``_element_frames``): the descent's spheres work from the link poses.
            self._element_batch = batch
            self._stamp += 1
            self._posed_key = key
        return self._T_links

    def _element_frames(self) -> Tuple[np.ndarray, np.ndarray]:
        """World poses (E, 4, 4) and bounding-sphere centres (E, 3) of the elements, posed."""
        if self._element_batch is None:
            T_elements, centres = self.element_poses(self._T_links[None])
            self._element_batch = T_elements[0], centres[0]
        return self._element_batch

    def element_poses(self, poses: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """World poses (K, E, 4, 4) and sphere centres (K, E, 3) of the elements at K poses.

        One numpy call each for a batch, instead of one per configuration in ``pose``.
        """
        T = np.matmul(poses[:, self.element_links], self._T_link_geometry)
        return T, self._sphere_centres(poses)

    def sphere_of(self, element: int):
        """World centre and radius of a sphere element at the current pose, else None."""
        if self.model.collision_elements[element].kind != 'sphere':
            return None
        return (self._element_frames()[0][element][:3, 3].copy(),
                self.model.collision_elements[element].radius)

    def box_of(self, element: int):
        """World pose and half extents of a box element at the current pose, else None."""
        item = self.model.collision_elements[element]
        if item.kind != 'box':
            return None
        return self._element_frames()[0][element], 0.5 * np.asarray(item.size)

    def element_distance(self, i: int, j: int):
        """Signed distance and nearest points of two elements' convex hulls.

        Where the hulls touch or nearly (MESH_SEARCH_MARGIN), the exact meshes'.
        """
        a, b = self.sphere_of(i), self.sphere_of(j)
        if a is not None and b is not None:
            return _sphere_sphere(a[0], a[1], b[0], b[1])
        result = _signed_distance(self.shape(i, False), self.shape(j, False))
        box_a, box_b = self.box_of(i), self.box_of(j)
        if result[0] > 0.0 and box_a is not None and box_b is not None:
            return (*_refine_box_box(*box_a, *box_b, result[1], result[2]), False)
        if result[0] <= MESH_SEARCH_MARGIN and (self.is_mesh[i] or self.is_mesh[j]):
            request = fcl.DistanceRequest(enable_nearest_points=True)
            exact = fcl.DistanceResult()
            distance = fcl.distance(self.shape(i, True), self.shape(j, True), request, exact)
            if distance > max(result[0], 0.0):  # the hulls (nearly) touch, the meshes do not
                points = exact.nearest_points
                return distance, np.array(points[0]), np.array(points[1]), False
        return result

    def shape(self, element: int, exact: bool) -> fcl.CollisionObject:
        """The exact or convex FCL object of an element, placed at the current pose."""
        item = self.elements[element]
        obj = item.exact if exact else item.convex
        stamps = self._posed_stamp[exact]
        if stamps[element] != self._stamp:
            if self._frames_stamp != self._stamp:
                T_elements = self._element_frames()[0]
                self._rotations = np.ascontiguousarray(T_elements[:, :3, :3])
                self._translations = np.ascontiguousarray(T_elements[:, :3, 3])
                self._frames_stamp = self._stamp
            obj.setRotation(self._rotations[element])
            obj.setTranslation(self._translations[element])
            stamps[element] = self._stamp
        return obj

    def element_sphere_centres(self, T_links: np.ndarray) -> np.ndarray:
        """World centres of the elements' bounding spheres: (E, 3), or (K, E, 3) for K poses."""
        if T_links is self._T_links:
            return self._element_frames()[1]
        return self._sphere_centres(T_links)

    def _sphere_centres(self, T_links: np.ndarray) -> np.ndarray:
        T = T_links[..., self.element_links, :, :]
        return (T[..., :3, :3] @ self.element_centres[:, :, None])[..., 0] + T[..., :3, 3]

    def _links_collide(self, a: int, b: int, exact: bool) -> bool:
        request = fcl.CollisionRequest()
        for i in np.nonzero(self.element_links == a)[0]:
            for j in np.nonzero(self.element_links == b)[0]:
                if fcl.collide(self.shape(i, exact), self.shape(j, exact), request,
                               fcl.CollisionResult()):
                    return True
        return False

    def _self_candidates(self, T_links: np.ndarray, cutoff: float) -> np.ndarray:
        """Indices into the element pairs whose bounding spheres are within ``cutoff``."""
        return np.nonzero(self.element_pair_gaps(T_links) < cutoff)[0]

    def self_proximities(self, q: np.ndarray, cutoff: float) -> List[Proximity]:
        """Nearest points of checked link pairs closer than ``cutoff`` [m] (convex hulls)."""
        T_links = self.pose(q)
        q = np.asarray(q, float)
        best: Dict[Tuple[int, int], Proximity] = {}
        candidates = self._self_candidates(T_links, cutoff)
        candidates = candidates[~self._pair_memo.beyond(q, candidates, cutoff)]
        for k in candidates.tolist():
            i, j = self._self_i[k], self._self_j[k]
            distance, p_a, p_b, penetrating = self.element_distance(i, j)
            self._pair_memo.store(q, k, distance)
            key = (self.elements[i].link, self.elements[j].link)
            if distance < cutoff and (key not in best or distance < best[key].distance):
                best[key] = Proximity(key[0], key[1], distance, p_a, p_b, penetrating)
        return list(best.values())

    def self_sphere_proximities(self, q: np.ndarray, cutoff: float):
        """Nearest points of checked link pairs closer than ``cutoff`` [m], on fitted spheres.

        The descent's self-repulsion (``kernels.sphere_self_proximities``): returns the link
        pairs' ``SphereProximities`` (``other`` is the second link, ``direction`` points from
        it toward the first) and the checked element pairs (indices into
        ``self_element_pairs``) that may touch: their sphere distance, less both deviations,
        is <= 0.
        """
        T_links = self.pose(q)
        # Every element as moving: the self-proximities do not read it.
        spheres = kernels.Spheres(
            self.element_links, self.element_centres, self.element_radii,
            np.arange(len(self.element_links)), self.sphere_starts, self.sphere_counts,
            self.sphere_links, self.sphere_local, self.sphere_radii, self.sphere_deviation,
            self._self_i, self._self_j)
        *found, touching = kernels.sphere_self_proximities(
            T_links, spheres, True, float(cutoff), len(self.model.link_names))
        return SphereProximities(*found), touching

    def self_collides(self, q: np.ndarray, exact: bool = True, candidates=None) -> bool:
        """True when two checked links touch at ``q``.

        ``candidates``: indices of the element pairs to test, when a batched broad phase
        already chose them (default: those whose bounding spheres touch).
        """
        T_links = self.pose(q)
        if candidates is None:
            candidates = self._self_candidates(T_links, 1e-9)
        request = fcl.CollisionRequest()
        for k in np.asarray(candidates, dtype=int).tolist():
            i, j = self._self_i[k], self._self_j[k]
            if fcl.collide(self.shape(i, exact), self.shape(j, exact), request,
                           fcl.CollisionResult()) and (
                    exact or not (self.is_mesh[i] or self.is_mesh[j]) or
                    fcl.distance(self.shape(i, True), self.shape(j, True),
                                 fcl.DistanceRequest(), fcl.DistanceResult())
                    <= MESH_SEARCH_MARGIN):
                return True
        return False

    def pair_distance(self, pair: int) -> float:
        """Distance of checked element pair ``pair``'s convex hulls at the posed q.

        Where the hulls touch or nearly (MESH_SEARCH_MARGIN), the exact meshes'. <= 0 in
        contact; FCL's may be a few per cent high (see _signed_distance).
        """
        i, j = self._self_i[pair], self._self_j[pair]
        a, b = self.sphere_of(i), self.sphere_of(j)
        if a is not None and b is not None:
            return _sphere_sphere(a[0], a[1], b[0], b[1])[0]
        meshes = (lambda: (self.shape(i, True), self.shape(j, True))) \
            if self.is_mesh[i] or self.is_mesh[j] else None
        return _distance_mesh_deciding(self.shape(i, False), self.shape(j, False), meshes)

    def element_pair_gaps(self, T_links: np.ndarray) -> np.ndarray:
        """Bounding-sphere gaps of the checked element pairs: (P,), or (K, P) for K poses."""
        centres = self.element_sphere_centres(T_links)
        i, j = self._self_i, self._self_j
        return (_norms(centres[..., i, :] - centres[..., j, :]) - self.element_radii[i]
                - self.element_radii[j])

    @property
    def self_element_pairs(self) -> Tuple[np.ndarray, np.ndarray]:
        """The checked element pairs as two index arrays (P,), (P,)."""
        return self._self_i, self._self_j

    def reach_radius(self) -> float:
        """Radius [m] about the root's origin of a sphere holding the robot in any configuration.

        An upper bound from the chain lengths.
        """
        if not len(self.elements):
            return 0.0
        roots = self.model.root_distances()[self.element_links]
        return float(np.max(roots + np.linalg.norm(self.element_centres, axis=1)
                            + self.element_radii))

    def link_bounding_radii(self) -> np.ndarray:
        """Per link, the radius about its origin of a sphere holding all its geometry (L,)."""
        radii = np.zeros(len(self.model.link_names))
        for element in self.elements:
            reach = np.linalg.norm(element.centre_link) + element.radius
            radii[element.link] = max(radii[element.link], reach)
        return radii


class CollisionWorld:
    """A robot's geometry and a fixed set of obstacles: distances and collision checks.

    Obstacles are culled with bounding spheres before any FCL call, so the cost follows the
    obstacles near the robot, not their number.
    """

    def __init__(self, robot: RobotGeometry, obstacles: Sequence[Obstacle] = ()):
        """Build FCL objects for the obstacles (names must be unique)."""
        self.robot = robot
        self.model = robot.model
        self.obstacles = tuple(obstacles)
        names = [o.name for o in self.obstacles]
        duplicates = sorted(n for n, count in collections.Counter(names).items() if count > 1)
        if duplicates:
            raise InputError(f'obstacle names must be unique; repeated: {duplicates}')
        self.obstacle_index = {name: i for i, name in enumerate(names)}
        placed = [_obstacle_object((o.kind, tuple(o.size), o.radius, o.length, o.mesh_path,
                                    tuple(o.mesh_scale)), o.T_world_obstacle.tobytes())
                  for o in self.obstacles]
        self._objects = [item[0] for item in placed]
        self._centres = np.array([item[1] for item in placed]).reshape(-1, 3)
        self._radii = np.array([item[2] for item in placed])
        # Obstacles the robot cannot come near in any configuration are left out of every
        # query (the root link is fixed in the world): the active ones, by index.
        reach = robot.reach_radius() + _CULL_MARGIN
        self._active = np.nonzero(_norms(self._centres) - self._radii < reach)[0]
        self._active_centres = self._centres[self._active]
        self._active_radii = self._radii[self._active]
        self._shapes = self._analytic_shapes()
        self._active_mesh = np.array([self.obstacles[o].kind == 'mesh' for o in self._active],
                                     dtype=bool)
        # The fitted spheres and the active obstacles as the compiled kernels take them.
        self.kernel_obstacles = kernels.Obstacles(*self._analytic_obstacles(),
                                                  self._active_centres, self._active_radii)
        # Element-obstacle distances, flat index element * len(active) + column.
        self._obstacle_memo = DistanceMemo(np.repeat(robot.element_levers.T,
                                                     len(self._active), axis=0))
        self._near_key = None
        self._gaps_stamp = -1
        self._gaps_refined = -np.inf
        self._gaps_covered = False
        # A fixed repulsive control point is probed as a tiny sphere, one object moved to
        # each point: python-fcl keeps 32 bytes of every CollisionObject it ever built.
        self._point_probe = fcl.CollisionObject(fcl.Sphere(1e-6))
        # Elements on links that no planned joint moves (the base) are never refined twice:
        # their bounds are measured once, as far as the cover spheres go (batch_gaps).
        moves = (robot.element_levers > 0.0).any(axis=0)
        self.fixed_elements = np.nonzero(~moves)[0]
        self._fixed_gaps = None
        self._moving = np.arange(len(moves))  # the elements batch_gaps refines
        if len(self.fixed_elements):
            rest = self.model.link_pose_batch(np.zeros((1, self.model.dof)))
            self._fixed_gaps = self.batch_gaps(rest, np.inf)[0, self.fixed_elements]
            self._moving = np.nonzero(moves)[0]
        self.kernel_spheres = kernels.Spheres(
            robot.element_links, robot.element_centres, robot.element_radii, self._moving,
            robot.sphere_starts, robot.sphere_counts, robot.sphere_links, robot.sphere_local,
            robot.sphere_radii, robot.sphere_deviation, *robot.self_element_pairs)

    @property
    def active_obstacles(self) -> np.ndarray:
        """Indices of the obstacles within the robot's reach plus 1 m.

        The others are never queried: no configuration brings the robot near them.
        """
        return self._active

    @property
    def has_mesh_obstacles(self) -> bool:
        """True when an active obstacle is a mesh (its distances come from FCL)."""
        return bool(self._active_mesh.any())

    @property
    def obstacle_names(self) -> Tuple[str, ...]:
        """Names of the obstacles, in index order."""
        return tuple(o.name for o in self.obstacles)

    def _near_shapes(self, near: np.ndarray):
        """The analytic shapes of the obstacles ``near`` (indices), numbered 0..len(near)-1."""
        key = near.tobytes()
        if key == self._near_key:
            return self._near_cache
        count, boxes, cylinders, spheres = self._shapes
        remap = np.full(count, -1)
        remap[near] = np.arange(len(near))

        def framed(group):
            index, A, b, *rest = group
            keep = remap[index] >= 0
            A = A.reshape(3, -1, 3)[:, keep].reshape(3, -1)
            return (remap[index[keep]], A, b[keep], *[r[keep] for r in rest])
        index, centre, radius = spheres
        keep = remap[index] >= 0
        self._near_key = key
        self._near_cache = (len(near), framed(boxes), framed(cylinders),
                            (remap[index[keep]], centre[keep], radius[keep]))
        return self._near_cache

    def _analytic_obstacles(self):
        """The active obstacles as the sphere kernels take them (``kernels.BOX`` ...).

        Kinds (A,) (-1: a mesh, which FCL measures), rotations (A, 3, 3), translations
        (A, 3), sizes (A, 3): half extents, (radius, half length, 0), (radius, 0, 0).
        """
        kinds = np.full(len(self._active), -1, dtype=np.int64)
        sizes = np.zeros((len(self._active), 3))
        T = np.array([self.obstacles[o].T_world_obstacle for o in self._active]).reshape(
            -1, 4, 4)
        for column, o in enumerate(self._active.tolist()):
            item = self.obstacles[o]
            if item.kind == 'box':
                kinds[column], sizes[column] = kernels.BOX, 0.5 * np.asarray(item.size, float)
            elif item.kind == 'cylinder':
                kinds[column] = kernels.CYLINDER
                sizes[column, :2] = item.radius, 0.5 * item.length
            elif item.kind == 'sphere':
                kinds[column], sizes[column, 0] = kernels.SPHERE, item.radius
        return (kinds, np.ascontiguousarray(T[:, :3, :3]), np.ascontiguousarray(T[:, :3, 3]),
                sizes)

    def _analytic_shapes(self):
        """Obstacles grouped by kind as arrays for ``signed_distances_to_obstacles``."""
        def frames(indices):
            T = np.array([self.obstacles[i].T_world_obstacle for i in indices]).reshape(-1, 4, 4)
            return T[:, :3, :3], T[:, :3, 3]
        kinds = [o.kind for o in self.obstacles]
        box = [i for i, k in enumerate(kinds) if k == 'box']
        cylinder = [i for i, k in enumerate(kinds) if k == 'cylinder']
        # Spheres exactly; meshes by their bounding spheres (a lower bound of the distance).
        sphere = [i for i, k in enumerate(kinds) if k in ('sphere', 'mesh')]
        R_box, t_box = frames(box)
        R_cyl, t_cyl = frames(cylinder)
        half = np.array([self.obstacles[i].size for i in box], float).reshape(-1, 3) / 2.0
        return (len(kinds),
                (np.array(box, dtype=int), *_frame_arrays(R_box, t_box), half),
                (np.array(cylinder, dtype=int), *_frame_arrays(R_cyl, t_cyl),
                 np.array([self.obstacles[i].radius for i in cylinder], float),
                 np.array([self.obstacles[i].length for i in cylinder], float) / 2.0),
                (np.array(sphere, dtype=int), self._centres[sphere],
                 np.array([self.obstacles[i].radius if self.obstacles[i].kind == 'sphere'
                           else self._radii[i] for i in sphere], float)))

    def _gaps(self, T_links: np.ndarray, refine_below: float, covers: bool = True
              ) -> np.ndarray:
        """Lower bounds (E, A) of element-obstacle distances at one pose; see batch_gaps.

        Cached for the current pose; a later query at that pose asking for no more
        refinement reuses it. Refined only as far as asked: the descent's repulsion needs
        its influence distance (refining it to _REFINE_WITHIN as the verification does cost
        the descent 12 % per iteration), and no cover spheres (``covers``).
        """
        robot = self.robot
        current = T_links is robot._T_links
        if current and self._gaps_stamp == robot._stamp and \
                self._gaps_refined >= refine_below and (self._gaps_covered or not covers):
            return self._gaps_cache.copy()
        gaps = self.batch_gaps(T_links[None], refine_below, covers)[0]
        if current:
            self._gaps_cache, self._gaps_stamp = gaps, robot._stamp
            self._gaps_refined, self._gaps_covered = refine_below, covers
        return gaps.copy()

    def _element_obstacle_distance(self, element: int, obstacle: int, exact: bool = False):
        """Signed distance and nearest points (link's, obstacle's) of an element-obstacle pair.

        Sphere pairs are analytic; mesh obstacles go to FCL first (see _signed_distance).
        """
        kind = self.obstacles[obstacle].kind
        if kind == 'sphere':
            sphere = self.robot.sphere_of(element)
            if sphere is not None:
                item = self.obstacles[obstacle]
                return _sphere_sphere(sphere[0], sphere[1], item.T_world_obstacle[:3, 3],
                                      item.radius)
        result = _signed_distance(self.robot.shape(element, exact), self._objects[obstacle],
                                  b_is_mesh=kind == 'mesh')
        if result[0] <= MESH_SEARCH_MARGIN and not exact and self.robot.is_mesh[element]:
            on_mesh = _signed_distance(self.robot.shape(element, True),
                                       self._objects[obstacle], b_is_mesh=kind == 'mesh')
            if on_mesh[0] > max(result[0], 0.0):  # the hull (nearly) touches, the mesh not
                return on_mesh
        box = self.robot.box_of(element)
        if result[0] > 0.0 and kind == 'box' and box is not None:
            item = self.obstacles[obstacle]
            return (*_refine_box_box(*box, item.T_world_obstacle, 0.5 * np.asarray(item.size),
                                     result[1], result[2]), False)
        return result

    def obstacle_proximities(self, q: np.ndarray, cutoff: np.ndarray) -> List[Proximity]:
        """Nearest points of every link to every obstacle within ``cutoff`` of it.

        Args:
            q: planned configuration (n,).
            cutoff: per obstacle, the distance beyond which it is of no interest (O,) [m]
                (that obstacle's influence distance ρ0).

        Returns:
            One Proximity per (link, obstacle) pair closer than the obstacle's cutoff, from
            the links' convex hulls; a link's nearest element stands for the link.
        """
        if not len(self._active):
            return []
        T_links = self.robot.pose(q)
        q = np.asarray(q, float)
        cutoff = np.asarray(cutoff, float)
        # Without the cover spheres: at one configuration FCL on the few pairs the exact
        # obstacle shapes leave within ρ0 costs less than the cover stage (measured when
        # the descent used this: 13-17 % faster on MotionBenchMaker scenes, the same paths).
        within = self._gaps(T_links, float(cutoff.max()), covers=False) < \
            cutoff[self._active][None, :]
        # No joint moves the fixed elements: their force would add no torque. (Their contact
        # with an obstacle is a start in collision, refused before any descent.)
        within[self.fixed_elements] = False
        elements, columns = np.nonzero(within)
        entries = elements * len(self._active) + columns
        near = ~self._obstacle_memo.beyond(q, entries, cutoff[self._active][columns])
        best: Dict[Tuple[int, int], Proximity] = {}
        for e, o, entry in zip(elements[near].tolist(), self._active[columns[near]].tolist(),
                               entries[near].tolist()):
            element = self.robot.elements[e]
            distance, p_link, p_other, penetrating = self._element_obstacle_distance(e, o)
            self._obstacle_memo.store(q, entry, distance)
            if distance >= cutoff[o]:
                continue
            key = (element.link, o)
            if key not in best or distance < best[key].distance:
                best[key] = Proximity(element.link, o, distance, p_link, p_other, penetrating)
        return list(best.values())

    def descent_proximities(self, q: np.ndarray, cutoff: np.ndarray, self_cutoff: float
                            ) -> Tuple[SphereProximities, SphereProximities, bool]:
        """The descent's repulsion and contact verdict at ``q``, from the fitted spheres.

        Args:
            q: planned configuration (n,).
            cutoff: per obstacle, its influence distance ρ0 (O,) [m].
            self_cutoff: the influence distance between the robot's own links [m].

        Returns:
            The (link, obstacle) pairs closer than the obstacle's cutoff; the checked link
            pairs closer than ``self_cutoff`` (``other`` is the second link); both measured
            on the links' fitted spheres (inside the convex hulls: at least the hulls'
            distance, at most the spheres' deviation more; mesh obstacles with FCL). And
            whether the robot touches: FCL decides every pair whose sphere distance, less
            the deviation, is <= 0 (the convex hulls, the exact mesh where a hull touches,
            as ``in_collision(exact=False)``).
        """
        robot = self.robot
        T_links = robot.pose(q)
        empty = _EMPTY_INDICES
        obstacle_proximities, elements, columns, touching = NO_PROXIMITIES, empty, empty, False
        if len(self._active):
            obstacle_proximities, (elements, columns), touching = \
                self._sphere_obstacle_proximities(T_links, np.asarray(cutoff, float))
        self_proximities, self_touching = NO_PROXIMITIES, empty
        if robot.self_collision:
            self_proximities, self_touching = robot.self_sphere_proximities(q, self_cutoff)
        touching = touching or self.sphere_contact(q, elements, columns, self_touching)
        return obstacle_proximities, self_proximities, touching

    def _sphere_obstacle_proximities(self, T_links: np.ndarray, cutoff: np.ndarray):
        """Link-obstacle part of ``descent_proximities``, at the posed configuration.

        Returns the ``SphereProximities``, the (elements, columns of ``active_obstacles``)
        pairs FCL must decide contact of, and True when a mesh obstacle (measured with FCL)
        already touches.
        """
        *found, elements, columns = kernels.sphere_obstacle_proximities(
            T_links, self.kernel_spheres, self.kernel_obstacles, cutoff[self._active],
            len(self.model.link_names))
        links, columns_found, distances, p_link, p_other, directions = found
        found = SphereProximities(links, self._active[columns_found], distances, p_link,
                                  p_other, directions)
        meshes, touching = self.mesh_obstacle_proximities(cutoff)
        if len(meshes.link):
            found = SphereProximities(*(np.concatenate([x, y]) for x, y in zip(found, meshes)))
        return found, (elements, columns), touching

    def mesh_obstacle_proximities(self, cutoff: np.ndarray) -> Tuple[SphereProximities, bool]:
        """The mesh obstacles' nearest points (FCL, convex hulls) at the posed configuration.

        The fitted spheres have no analytic distance to a mesh: per (link, mesh obstacle)
        within the obstacle's ``cutoff`` (O,), FCL's nearest points; and whether one touches.
        """
        if not self.has_mesh_obstacles:
            return NO_PROXIMITIES, False
        robot = self.robot
        centres = robot.element_sphere_centres(robot._T_links)
        mesh_columns = np.nonzero(self._active_mesh)[0]
        gaps = (_norms(centres[:, None, :] - self._active_centres[mesh_columns][None])
                - robot.element_radii[:, None] - self._active_radii[mesh_columns][None, :])
        gaps[self.fixed_elements] = np.inf
        best: Dict[Tuple[int, int], Tuple] = {}
        touching = False
        for e, column in zip(*(index.tolist() for index in np.nonzero(
                gaps < cutoff[self._active[mesh_columns]][None, :]))):
            o = int(self._active[mesh_columns[column]])
            distance, p_link, p_other, _ = self._element_obstacle_distance(e, o)
            touching = touching or distance <= 0.0
            key = (robot.elements[e].link, o)
            if distance < cutoff[o] and (key not in best or distance < best[key][2]):
                best[key] = (key[0], o, distance, p_link, p_other,
                             away(p_link, p_other, robot._T_links[key[0], :3, 3]))
        if not best:
            return NO_PROXIMITIES, touching
        return SphereProximities(*(np.array(column) for column in zip(*best.values()))), \
            touching

    def sphere_contact(self, q: np.ndarray, elements: np.ndarray, columns: np.ndarray,
                       self_pairs: np.ndarray) -> bool:
        """Whether the pairs the fitted spheres could not clear touch at ``q`` (FCL decides).

        ``elements``/``columns``: element-obstacle pairs (columns index
        ``active_obstacles``); ``self_pairs``: checked element pairs. Convex hulls, the
        exact mesh where a hull touches, as ``in_collision(exact=False)``.
        """
        if not len(elements) and not len(self_pairs):
            return False
        self.robot.pose(q)
        return self._touching(q, (elements, self._active[columns]), bool(len(self_pairs)),
                              False, self_pairs)

    def point_proximities(self, p_world: np.ndarray, cutoff: np.ndarray,
                          meshes_only: bool = False):
        """Obstacles within ``cutoff`` (O,) of a point: (distance, nearest point, index) each.

        ``meshes_only``: only the mesh obstacles (the compiled field measures the others).
        """
        if not len(self._active):
            return []
        cutoff = np.asarray(cutoff, float)
        gap = _norms(self._active_centres - p_world) - self._active_radii
        near = gap < cutoff[self._active]
        if meshes_only:
            near &= self._active_mesh
        probe = self._point_probe
        probe.setTranslation(np.asarray(p_world, float))
        out = []
        for o in self._active[np.nonzero(near)[0]].tolist():
            item = self.obstacles[o]
            if item.kind == 'sphere':
                distance, _, p_other, _ = _sphere_sphere(
                    np.asarray(p_world, float), 0.0, item.T_world_obstacle[:3, 3], item.radius)
            else:
                distance, _, p_other, _ = _signed_distance(probe, self._objects[o],
                                                           b_is_mesh=item.kind == 'mesh')
            if distance < cutoff[o]:
                out.append((distance, p_other, o))
        return out

    def in_collision(self, q: np.ndarray, exact: bool = True) -> bool:
        """True when the robot at ``q`` touches an obstacle or itself.

        Args:
            q: planned configuration.
            exact: check the exact link meshes (True) or their convex hulls (the search's
                check, screened on the fitted spheres: ``first_collision``).

        The exact check is the verification's and the endpoints': its pairs are screened by
        bounds that hold rigorously (bounding spheres, then the cover spheres, whose union
        contains every triangle of the link), not by the fitted spheres, whose deviation is
        measured on samples of the surface.
        """
        if not exact:
            return self.first_collision(np.asarray(q, float)[None], False) == 0
        T_links = self.robot.pose(q)
        elements, columns = np.nonzero(self._gaps(T_links, 0.0) <= 0.0)
        return self._touching(q, (elements, self._active[columns]), self.robot.self_collision,
                              True, None)

    def _touching(self, q, obstacle_pairs, check_self: bool, exact: bool,
                  self_candidates: Optional[np.ndarray], padding: float = 0.0) -> bool:
        """Ask FCL about the pairs the bounds could not clear, at the posed ``q``.

        ``obstacle_pairs`` are (elements, obstacles) index arrays; ``self_candidates`` the
        checked element pairs to test (None: those whose bounding spheres touch). With a
        ``padding``, an obstacle pair closer than it counts as touching (measured on the
        convex hulls, which contain the exact meshes).
        """
        request = fcl.CollisionRequest()
        if len(obstacle_pairs[0]):
            for e, o in zip(*(index.tolist() for index in obstacle_pairs)):
                if padding > 0.0:
                    if self.obstacle_distance(e, o) <= padding:
                        return True
                elif fcl.collide(self.robot.shape(e, exact), self._objects[o], request,
                                 fcl.CollisionResult()) and (
                        exact or not self.robot.is_mesh[e] or
                        fcl.distance(self.robot.shape(e, True), self._objects[o],
                                     fcl.DistanceRequest(), fcl.DistanceResult())
                        <= MESH_SEARCH_MARGIN):
                    return True
        return check_self and self.robot.self_collides(q, exact, self_candidates)

    def first_collision(self, configurations: np.ndarray, exact: bool = True,
                        padding: float = 0.0) -> int:
        """Index of the first configuration (in the given order) in collision, or -1.

        With a ``padding`` [m], coming closer than it to an obstacle counts as collision.

        The search's check (convex hulls, ``exact`` False): the fitted spheres clear most
        pairs in one compiled pass over the configurations (``kernels.first_sphere_contact``:
        kinematics and sphere distances, in order; a hull is not farther than its spheres
        less their deviation, measured on samples). FCL decides the pairs of a configuration
        that they cannot clear (the exact mesh where a mesh link's hull touches), and the
        pass resumes after it. With ``exact``, each configuration gets ``in_collision``'s
        rigorous check.
        """
        Q = np.ascontiguousarray(configurations, dtype=float).reshape(-1, self.model.dof)
        if exact:
            if padding:
                raise ValueError('a padding applies to the search\'s check (exact=False)')
            return next((k for k, q in enumerate(Q) if self.in_collision(q, True)), -1)
        robot = self.robot
        check_self = bool(robot.self_collision and len(robot.self_element_pairs[0]))
        start = 0
        while start < len(Q):
            k, elements, columns, pairs = kernels.first_sphere_contact(
                Q, start, self.model.kernel_kinematics, self.kernel_spheres,
                self.kernel_obstacles, float(padding), check_self)
            if k < 0:
                return -1
            robot.pose(Q[k])
            if self._touching(Q[k], (elements, self._active[columns]), check_self, exact,
                              pairs, padding):
                return k
            start = k + 1
        return -1

    def batch_gaps(self, poses: np.ndarray, refine_below: float, covers: bool = True
                   ) -> np.ndarray:
        """Lower bounds (K, E, A) of element-obstacle distances at K poses (K, L, 4, 4).

        Columns are the active obstacles (``active_obstacles``), the ones the robot can reach.

        Three stages, each only where the previous one leaves a bound under
        ``refine_below`` (a collision check needs 0, a repulsion its influence distance):
        element bounding spheres against obstacle bounding spheres, then against the exact
        obstacle shapes, then (with ``covers``) the element's cover spheres against them
        (mesh obstacles keep their bounding sphere). The cost follows the elements near
        obstacles, not their number.
        """
        robot = self.robot
        K = len(poses)
        centres = robot.element_sphere_centres(poses)
        gaps = (_norms(centres[:, :, None, :] - self._active_centres[None, None])
                - robot.element_radii[None, :, None] - self._active_radii[None, None, :])
        moving = self._moving
        if self._fixed_gaps is not None:  # the fixed elements' bounds were measured once
            gaps[:, self.fixed_elements] = self._fixed_gaps
        near = gaps[:, moving]
        obstacles = np.nonzero((near < refine_below).any(axis=(0, 1)))[0]
        if not len(obstacles):
            return gaps
        shapes = self._near_shapes(self._active[obstacles])
        radii = robot.element_radii[moving]
        exact = signed_distances_to_obstacles(centres[:, moving].reshape(-1, 3), shapes).reshape(
            K, -1, len(obstacles)) - radii[None, :, None]
        block = np.maximum(near[:, :, obstacles], exact)
        rows, columns = np.nonzero((block < refine_below).any(axis=2))
        elements = moving[columns]
        if len(rows) and covers:
            counts = robot.cover_counts[elements]
            # Every cover sphere of every (pose, element) to refine, as flat gathers.
            starts = np.cumsum(counts) - counts
            spheres = np.repeat(robot.cover_starts[elements] - starts, counts) + \
                np.arange(int(counts.sum()))
            T_spheres = poses[np.repeat(rows, counts), robot.cover_links[spheres]]
            cover = (T_spheres[:, :3, :3] @ robot.cover_centres[spheres][:, :, None])[:, :, 0] \
                + T_spheres[:, :3, 3]
            distances = signed_distances_to_obstacles(cover, shapes)
            distances -= robot.cover_radii[spheres][:, None]
            fine = np.minimum.reduceat(distances, starts, axis=0)  # (pairs, len(obstacles))
            block[rows, columns] = np.maximum(block[rows, columns], fine)
        near[:, :, obstacles] = block
        gaps[:, moving] = near
        return gaps

    def batch_contact_bounds(self, poses: np.ndarray, refine_below: float
                             ) -> Tuple[np.ndarray, np.ndarray]:
        """``contact_bounds`` at K link poses (K, L, 4, 4): (K, E, A) and (K, P).

        The element-obstacle bounds are refined only below ``refine_below`` (see batch_gaps).
        """
        robot = self.robot
        gaps = self.batch_gaps(poses, refine_below)
        pair_gaps = robot.element_pair_gaps(poses) if robot.self_collision else \
            np.zeros((len(poses), 0))
        return gaps, pair_gaps

    def contact_bounds(self, q: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Lower bounds, without FCL, of the distances that a motion from ``q`` may close [m].

        Returns the element-obstacle bounds (E, A) of ``_gaps`` (cover spheres against the
        exact shapes where near; columns are ``active_obstacles``) and the checked element
        pairs' bounding-sphere gaps (P,). ``obstacle_distance`` and ``RobotGeometry.pair_distance``
        measure any of them with FCL.
        """
        robot = self.robot
        T_links = robot.pose(q)
        gaps = self._gaps(T_links, _REFINE_WITHIN)
        pair_gaps = robot.element_pair_gaps(T_links) if robot.self_collision else np.zeros(0)
        return gaps, pair_gaps

    def obstacle_distance(self, element: int, obstacle: int) -> float:
        """Distance of an element's convex hull to an obstacle at the posed q.

        Where the hull touches or nearly (MESH_SEARCH_MARGIN), the exact mesh's. <= 0 in
        contact; FCL's may be a few per cent high (see _signed_distance).
        """
        if self.obstacles[obstacle].kind == 'sphere':
            sphere = self.robot.sphere_of(element)
            if sphere is not None:
                item = self.obstacles[obstacle]
                return _sphere_sphere(sphere[0], sphere[1], item.T_world_obstacle[:3, 3],
                                      item.radius)[0]
        obstacle_object = self._objects[obstacle]
        meshes = (lambda: (self.robot.shape(element, True), obstacle_object)) \
            if self.robot.is_mesh[element] else None
        return _distance_mesh_deciding(self.robot.shape(element, False), obstacle_object,
                                       meshes)

    def clearance(self, q: np.ndarray, exact: bool = True, cutoff: float = np.inf,
                  chunk: int = 256) -> float:
        """Smallest robot-obstacle distance at ``q`` (n,), or over configurations (K, n) [m].

        Negative when penetrating; distances above ``cutoff`` are reported as ``cutoff`` (inf:
        no limit), and obstacles out of the robot's reach (see ``active_obstacles``) as inf.
        The broad phase runs batched; FCL measures pairs in the order of their lower bounds
        until the next bound is no smaller than the best distance found.
        """
        best = float(cutoff)
        if not len(self._active):
            return best
        configurations = np.asarray(q, float).reshape(-1, self.model.dof)
        for begin in range(0, len(configurations), chunk):
            block = configurations[begin:begin + chunk]
            poses = self.model.link_pose_batch(block)
            gaps = self.batch_gaps(poses, _REFINE_WITHIN)
            elements = self.robot.element_poses(poses)  # one batch, not one per pose
            posed = -1
            for flat in np.argsort(gaps, axis=None).tolist():
                k, rest = divmod(flat, gaps.shape[1] * gaps.shape[2])
                e, o = divmod(rest, gaps.shape[2])
                if gaps[k, e, o] >= best:
                    break
                if k != posed:
                    self.robot.pose(block[k], poses[k], (elements[0][k], elements[1][k]))
                    posed = k
                best = min(best, self._element_obstacle_distance(
                    e, int(self._active[o]), exact)[0])
        return best


def parse_srdf_disabled_pairs(text: str) -> FrozenSet[Tuple[str, str]]:
    """Link pairs of an SRDF's ``<disable_collisions link1= link2=>`` elements."""
    from xml.etree import ElementTree
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise InputError(f'cannot parse the SRDF: {error}') from error
    return frozenset((e.get('link1'), e.get('link2')) for e in root.iter('disable_collisions')
                     if e.get('link1') and e.get('link2'))
