# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Collision geometry with python-fcl: link and obstacle shapes, distances, collision checks.

Two versions of every link mesh are kept: its convex hull (``fcl.Convex``), which gives fast
signed distances with nearest points for the descent, and the exact triangle mesh
(``fcl.BVHModel``), against which every published path is validated. Obstacles are always
exact. A broad phase of bounding spheres, vectorized over all link-obstacle pairs, keeps
obstacles out of reach of every influence distance from costing an FCL call.
"""

import collections
from dataclasses import dataclass, field
import functools
import itertools
import math
import os
from typing import Dict, FrozenSet, List, NamedTuple, Sequence, Tuple

import fcl
import numpy as np
import trimesh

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


def _fcl_transform(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(T[:3, :3], T[:3, 3])


class Proximity(NamedTuple):
    """The nearest points of one link and one obstacle (or another link)."""

    link: int  # index into RobotModel.link_names
    other: int  # obstacle index, or the other link's index for self-proximity
    distance: float  # [m]; negative when penetrating (depth where FCL gives one)
    p_world_link: np.ndarray  # (3,) nearest point on the link
    p_world_other: np.ndarray  # (3,) nearest point on the obstacle / other link
    penetrating: bool


class _Element(NamedTuple):
    link: int
    T_link_geometry: np.ndarray
    convex: fcl.CollisionObject
    exact: fcl.CollisionObject
    centre_link: np.ndarray  # bounding-sphere centre in the link frame (3,)
    radius: float


def _signed_distance(a: fcl.CollisionObject, b: fcl.CollisionObject):
    """Distance and nearest points (world frame); negative with depth when penetrating."""
    request = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
    result = fcl.DistanceResult()
    distance = fcl.distance(a, b, request, result)
    points = result.nearest_points
    if distance > 0.0:
        return distance, np.array(points[0]), np.array(points[1]), False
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
    return 0.0, np.array(points[0]), np.array(points[1]), True


class RobotGeometry:
    """The collision shapes of a robot model and its checked self-collision pairs.

    Built once per model (meshes loaded, hulls computed, always-touching pairs sampled) and
    shared by the CollisionWorlds of that model. Not thread-safe: its FCL objects are posed in
    place, so each planning thread needs its own.
    """

    def __init__(self, model: RobotModel, disabled_pairs: Sequence[Tuple[str, str]] = (),
                 self_collision: bool = True, sample_always_colliding: int = 100,
                 seed: int = 0):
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
        """
        self.model = model
        self.elements = self._link_elements(model)
        self.element_links = np.array([e.link for e in self.elements], dtype=int)
        self.element_centres = np.array([e.centre_link for e in self.elements]).reshape(-1, 3)
        self.element_radii = np.array([e.radius for e in self.elements])
        self._T_link_geometry = np.array([e.T_link_geometry for e in self.elements]).reshape(
            -1, 4, 4)
        self._posed_key = None
        self._T_links = None
        self._T_elements = None
        # Elements get their FCL transform only when a query needs them at this pose.
        self._stamp = 0
        self._posed_stamp = {True: np.full(len(self.elements), -1),
                             False: np.full(len(self.elements), -1)}
        self.self_collision = self_collision
        pairs = self._self_collision_pairs(disabled_pairs, sample_always_colliding, seed) \
            if self_collision else []
        # Element pairs (i, j) of the checked link pairs, as two index arrays.
        self.self_pairs = tuple(pairs)
        element_pairs = [(i, j) for a, b in pairs
                         for i in np.nonzero(self.element_links == a)[0]
                         for j in np.nonzero(self.element_links == b)[0]]
        self._self_i = np.array([p[0] for p in element_pairs], dtype=int)
        self._self_j = np.array([p[1] for p in element_pairs], dtype=int)

    @staticmethod
    def _link_elements(model: RobotModel) -> List[_Element]:
        elements = []
        for element in model.collision_elements:
            if element.kind == 'mesh':
                vertices, faces = load_mesh(element.mesh_path, element.mesh_scale)
                hull_vertices, hull_faces = load_convex_hull(element.mesh_path,
                                                             element.mesh_scale)
                convex = _convex(hull_vertices, hull_faces)
                exact = _bvh(vertices, faces)
                centre, radius = _bounding_sphere('mesh', vertices=vertices)
            else:
                convex = exact = _primitive(element.kind, element.size, element.radius,
                                            element.length)
                centre, radius = _bounding_sphere(element.kind, element.size, element.radius,
                                                  element.length)
            T = element.T_link_geometry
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

    def pose(self, q: np.ndarray) -> np.ndarray:
        """Make ``q`` the pose of later queries; returns T_world_link (L, 4, 4).

        Only the link transforms are computed here; an element's FCL object is moved when a
        query first needs it (``shape``), so elements culled by the broad phase cost nothing.
        """
        key = np.asarray(q, float).tobytes()
        if key != self._posed_key:
            self._T_links = self.model.link_pose_array(q)
            self._T_elements = np.matmul(self._T_links[self.element_links],
                                         self._T_link_geometry)
            self._centres = (np.einsum('eij,ej->ei', self._T_links[self.element_links, :3, :3],
                                       self.element_centres)
                             + self._T_links[self.element_links, :3, 3])
            self._stamp += 1
            self._posed_key = key
        return self._T_links

    def shape(self, element: int, exact: bool) -> fcl.CollisionObject:
        """The exact or convex FCL object of an element, placed at the current pose."""
        item = self.elements[element]
        obj = item.exact if exact else item.convex
        stamps = self._posed_stamp[exact]
        if stamps[element] != self._stamp:
            T = self._T_elements[element]
            obj.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
            stamps[element] = self._stamp
        return obj

    def element_sphere_centres(self, T_links: np.ndarray) -> np.ndarray:
        """World centres (E, 3) of the elements' bounding spheres at the current pose."""
        if T_links is self._T_links:
            return self._centres
        T = T_links[self.element_links]
        return np.einsum('eij,ej->ei', T[:, :3, :3], self.element_centres) + T[:, :3, 3]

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
        if not len(self._self_i):
            return np.zeros(0, dtype=int)
        centres = self.element_sphere_centres(T_links)
        gap = (np.linalg.norm(centres[self._self_i] - centres[self._self_j], axis=1)
               - self.element_radii[self._self_i] - self.element_radii[self._self_j])
        return np.nonzero(gap < cutoff)[0]

    def self_proximities(self, q: np.ndarray, cutoff: float) -> List[Proximity]:
        """Nearest points of checked link pairs closer than ``cutoff`` [m] (convex hulls)."""
        T_links = self.pose(q)
        best: Dict[Tuple[int, int], Proximity] = {}
        for k in self._self_candidates(T_links, cutoff).tolist():
            i, j = self._self_i[k], self._self_j[k]
            distance, p_a, p_b, penetrating = _signed_distance(
                self.shape(i, False), self.shape(j, False))
            key = (self.elements[i].link, self.elements[j].link)
            if distance < cutoff and (key not in best or distance < best[key].distance):
                best[key] = Proximity(key[0], key[1], distance, p_a, p_b, penetrating)
        return list(best.values())

    def self_collides(self, q: np.ndarray, exact: bool = True) -> bool:
        """True when two checked links touch at ``q``."""
        T_links = self.pose(q)
        request = fcl.CollisionRequest()
        for k in self._self_candidates(T_links, 1e-9).tolist():
            i, j = self._self_i[k], self._self_j[k]
            if fcl.collide(self.shape(i, exact), self.shape(j, exact), request,
                           fcl.CollisionResult()):
                return True
        return False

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
        self._objects = []
        centres, radii = [], []
        for obstacle in self.obstacles:
            geometry, centre, radius = self._obstacle_geometry(obstacle)
            T = obstacle.T_world_obstacle
            self._objects.append(fcl.CollisionObject(geometry, _fcl_transform(T)))
            centres.append(T[:3, :3] @ centre + T[:3, 3])
            radii.append(radius)
        self._centres = np.array(centres).reshape(-1, 3)
        self._radii = np.array(radii)
        # A fixed repulsive control point is probed as a tiny sphere.
        self._point_probe = fcl.Sphere(1e-6)

    @staticmethod
    def _obstacle_geometry(obstacle: Obstacle):
        if obstacle.kind == 'mesh':
            vertices, faces = load_mesh(obstacle.mesh_path, tuple(obstacle.mesh_scale))
            centre, radius = _bounding_sphere('mesh', vertices=vertices)
            return _bvh(vertices, faces), centre, radius
        centre, radius = _bounding_sphere(obstacle.kind, obstacle.size, obstacle.radius,
                                          obstacle.length)
        return _primitive(obstacle.kind, obstacle.size, obstacle.radius,
                          obstacle.length), centre, radius

    @property
    def obstacle_names(self) -> Tuple[str, ...]:
        """Names of the obstacles, in index order."""
        return tuple(o.name for o in self.obstacles)

    def _gaps(self, T_links: np.ndarray) -> np.ndarray:
        """Lower bounds (E, O) of element-obstacle distances, from bounding spheres."""
        robot = self.robot
        centres = robot.element_sphere_centres(T_links)
        return (np.linalg.norm(centres[:, None, :] - self._centres[None, :, :], axis=2)
                - robot.element_radii[:, None] - self._radii[None, :])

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
        if not self._objects:
            return []
        T_links = self.robot.pose(q)
        cutoff = np.asarray(cutoff, float)
        elements, obstacles = np.nonzero(self._gaps(T_links) < cutoff[None, :])
        best: Dict[Tuple[int, int], Proximity] = {}
        for e, o in zip(elements.tolist(), obstacles.tolist()):
            element = self.robot.elements[e]
            distance, p_link, p_other, penetrating = _signed_distance(
                self.robot.shape(e, False), self._objects[o])
            if distance >= cutoff[o]:
                continue
            key = (element.link, o)
            if key not in best or distance < best[key].distance:
                best[key] = Proximity(element.link, o, distance, p_link, p_other, penetrating)
        return list(best.values())

    def point_proximities(self, p_world: np.ndarray, cutoff: np.ndarray):
        """Obstacles within ``cutoff`` (O,) of a point: (distance, nearest point, index) each."""
        if not self._objects:
            return []
        cutoff = np.asarray(cutoff, float)
        gap = np.linalg.norm(self._centres - p_world, axis=1) - self._radii
        probe = fcl.CollisionObject(self._point_probe, fcl.Transform(np.asarray(p_world, float)))
        out = []
        for o in np.nonzero(gap < cutoff)[0].tolist():
            distance, _, p_other, _ = _signed_distance(probe, self._objects[o])
            if distance < cutoff[o]:
                out.append((distance, p_other, o))
        return out

    def in_collision(self, q: np.ndarray, exact: bool = True) -> bool:
        """True when the robot at ``q`` touches an obstacle or itself.

        Args:
            q: planned configuration.
            exact: check the exact link meshes (True) or their convex hulls.
        """
        T_links = self.robot.pose(q)
        if self._objects:
            elements, obstacles = np.nonzero(self._gaps(T_links) <= 0.0)
            request = fcl.CollisionRequest()
            for e, o in zip(elements.tolist(), obstacles.tolist()):
                if fcl.collide(self.robot.shape(e, exact), self._objects[o], request,
                               fcl.CollisionResult()):
                    return True
        return self.robot.self_collision and self.robot.self_collides(q, exact)

    def free_distance(self, q: np.ndarray, probe: float = 0.05) -> float:
        """A lower bound of how far any robot point may move from ``q`` without contact [m].

        Per element-obstacle pair the bounding-sphere gap is already a lower bound; only
        pairs whose gap is under ``probe`` are measured with FCL (convex hulls, which contain
        the exact meshes). Checked link pairs count half, as two links approach each other at
        twice a point's speed. Zero or less means the hulls touch: check the exact meshes.
        """
        robot = self.robot
        T_links = robot.pose(q)
        best = np.inf
        if self._objects:
            gap = self._gaps(T_links)
            best = float(gap.min())
            if best < probe:
                elements, obstacles = np.nonzero(gap < probe)
                for e, o in zip(elements.tolist(), obstacles.tolist()):
                    request = fcl.DistanceRequest(enable_signed_distance=True)
                    distance = fcl.distance(robot.shape(e, False), self._objects[o], request,
                                            fcl.DistanceResult())
                    gap[e, o] = distance
                    if distance <= 0.0:
                        return distance
                best = float(gap.min())
        if robot.self_collision and len(robot._self_i):
            centres = robot.element_sphere_centres(T_links)
            i, j = robot._self_i, robot._self_j
            gap = (np.linalg.norm(centres[i] - centres[j], axis=1) - robot.element_radii[i]
                   - robot.element_radii[j])
            for k in np.nonzero(gap < 2.0 * probe)[0].tolist():
                distance = fcl.distance(robot.shape(i[k], False), robot.shape(j[k], False),
                                        fcl.DistanceRequest(enable_signed_distance=True),
                                        fcl.DistanceResult())
                if distance <= 0.0:
                    return distance
                gap[k] = distance
            best = min(best, 0.5 * float(gap.min()))
        return best

    def clearance(self, q: np.ndarray, exact: bool = True, cutoff: float = np.inf) -> float:
        """Smallest robot-obstacle distance at ``q`` [m]; negative when penetrating.

        Distances above ``cutoff`` are reported as ``cutoff`` (inf: no limit).
        """
        best = float(cutoff)
        if not self._objects:
            return best
        gap = self._gaps(self.robot.pose(q))
        # Nearest pairs first, so that far pairs are culled by the running minimum.
        for flat in np.argsort(gap, axis=None).tolist():
            e, o = divmod(flat, gap.shape[1])
            if gap[e, o] >= best:
                break
            distance, *_ = _signed_distance(self.robot.shape(e, exact), self._objects[o])
            best = min(best, distance)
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
