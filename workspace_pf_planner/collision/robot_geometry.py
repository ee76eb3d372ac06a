# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A robot's collision shapes, posed per configuration, and its self-collision pairs."""

import itertools
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

import fcl
import numpy as np

from ..model.robot_model import RobotModel
from .attached import attached_element_pairs
from .distances import nearest_points, PairSide, separation, touches
from .levers import DistanceMemo, link_levers, pair_joints
from .proximity import Proximity
from .shapes import element_geometry, load_convex_hull, shape_key
from .sphere_sets import element_cover, element_spheres, norms, spheres_in_link_frames


class LinkElement(NamedTuple):
    """One collision element of a link as FCL objects of its own, posed in place."""

    link: int
    T_link_geometry: np.ndarray  # (4, 4)
    convex: fcl.CollisionObject
    exact: fcl.CollisionObject
    centre_link: np.ndarray  # bounding-sphere centre in the link frame (3,)
    radius: float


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
        self.elements = _link_elements(model)
        # Mesh elements are checked on their convex hulls first; where a hull touches, the
        # exact mesh decides (a non-convex link's hull can touch while the link does not).
        self.is_mesh = np.array([element.kind == 'mesh' for element in
                                 model.collision_elements], dtype=bool)
        self.element_links = np.array([e.link for e in self.elements], dtype=int)
        self.element_centres = np.array([e.centre_link for e in self.elements]).reshape(-1, 3)
        self.element_radii = np.array([e.radius for e in self.elements])
        self._T_link_geometry = np.array([e.T_link_geometry for e in self.elements]).reshape(
            -1, 4, 4)
        (self.cover_links, self.cover_centres, self.cover_radii, self.cover_starts,
         self.cover_counts) = spheres_in_link_frames(
            model.collision_elements, self.element_links, element_cover)
        self.hull_vertices, self.hull_starts, self.hull_counts = _hull_vertices(
            model.collision_elements)
        self._posed_key = None
        self._T_links = None
        self._element_batch = None
        # Elements get their FCL transform only when a query needs them at this pose.
        self._stamp = 0
        self._posed_stamp = {True: [-1] * len(self.elements), False: [-1] * len(self.elements)}
        self._frames_stamp = -1
        self.self_collision = self_collision
        if not self_collision:
            pairs = []
        elif checked_pairs is not None:
            pairs = [(int(a), int(b)) for a, b in checked_pairs]
        else:
            pairs = _sample_self_pairs(self, disabled_pairs, sample_always_colliding, seed)
        self.self_pairs = tuple(pairs)
        element_pairs = [(i, j) for a, b in pairs
                         for i in np.nonzero(self.element_links == a)[0]
                         for j in np.nonzero(self.element_links == b)[0]]
        if self_collision:
            # Held objects collide with the other links too (``collision.attached``).
            element_pairs += attached_element_pairs(model, self.element_links, element_pairs)
        self._self_i = np.array([p[0] for p in element_pairs], dtype=int)
        self._self_j = np.array([p[1] for p in element_pairs], dtype=int)
        # How fast each planned joint moves each link's and element's points (n, L), (n, E),
        # and the joints that change each checked pair's distance (P, n).
        self.link_levers = link_levers(model, self.link_bounding_radii())
        self.element_levers = self.link_levers[:, self.element_links]
        i, j = self._self_i, self._self_j
        self.pair_joints = pair_joints(model, self.element_levers[:, i],
                                       self.element_levers[:, j])
        self._pair_memo = DistanceMemo(
            self.pair_joints * (self.element_levers[:, i] + self.element_levers[:, j]).T)
        # The descent's spheres (fitted inside each element) in the link frames.
        (self.sphere_links, self.sphere_local, self.sphere_radii, self.sphere_starts,
         self.sphere_counts) = spheres_in_link_frames(
            model.collision_elements, self.element_links,
            lambda *shape: element_spheres(*shape)[:2])
        self.sphere_deviation = np.array(
            [element_spheres(*shape_key(element))[2] for element in model.collision_elements],
            float)

    # --- posing -------------------------------------------------------------------------

    def pose(self, q: np.ndarray, T_links: Optional[np.ndarray] = None,
             batch: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> np.ndarray:
        """Make ``q`` the pose of later queries; return T_world_link (L, 4, 4).

        Only the link transforms are computed here; an element's FCL object is moved when a
        query first needs it (``shape``), so elements culled by the broad phase cost nothing.
        ``T_links``, when given, are this q's link poses from a batched FK, and ``batch`` its
        element poses and sphere centres from ``element_poses``.
        """
        key = np.asarray(q, float).tobytes()
        if key != self._posed_key:
            self._T_links = self.model.link_pose_array(q) if T_links is None else T_links
            self._element_batch = batch
            self._stamp += 1
            self._posed_key = key
        return self._T_links

    @property
    def link_poses(self) -> Optional[np.ndarray]:
        """Return T_world_link (L, 4, 4) at the current pose (None before the first)."""
        return self._T_links

    @property
    def pose_stamp(self) -> int:
        """Return a number that changes whenever the pose does: a key for per-pose caches."""
        return self._stamp

    def _element_frames(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return world poses (E, 4, 4) and bounding-sphere centres (E, 3) of the elements."""
        if self._element_batch is None:
            T_elements, centres = self.element_poses(self._T_links[None])
            self._element_batch = T_elements[0], centres[0]
        return self._element_batch

    def element_poses(self, poses: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return world poses (K, E, 4, 4) and sphere centres (K, E, 3) at K link poses."""
        T = np.matmul(poses[:, self.element_links], self._T_link_geometry)
        return T, self._sphere_centres(poses)

    def element_sphere_centres(self, T_links: np.ndarray) -> np.ndarray:
        """Return world centres of the bounding spheres: (E, 3), or (K, E, 3) for K poses."""
        if T_links is self._T_links:
            return self._element_frames()[1]
        return self._sphere_centres(T_links)

    def _sphere_centres(self, T_links: np.ndarray) -> np.ndarray:
        T = T_links[..., self.element_links, :, :]
        return (T[..., :3, :3] @ self.element_centres[:, :, None])[..., 0] + T[..., :3, 3]

    def shape(self, element: int, exact: bool) -> fcl.CollisionObject:
        """Return the exact or convex FCL object of an element, placed at the current pose."""
        item = self.elements[element]
        obj = item.exact if exact else item.convex
        stamps = self._posed_stamp[exact]
        if stamps[element] != self._stamp:
            if self._frames_stamp != self._stamp:
                # Contiguous arrays: setRotation/setTranslation from them cost half of
                # setTransform(fcl.Transform(R, t)) from slices, with the same result.
                T_elements = self._element_frames()[0]
                self._rotations = np.ascontiguousarray(T_elements[:, :3, :3])
                self._translations = np.ascontiguousarray(T_elements[:, :3, 3])
                self._frames_stamp = self._stamp
            obj.setRotation(self._rotations[element])
            obj.setTranslation(self._translations[element])
            stamps[element] = self._stamp
        return obj

    def side(self, element: int, exact: bool = False) -> PairSide:
        """Return an element at the current pose as one side of a pair query."""
        item = self.model.collision_elements[element]
        sphere = box = None
        if item.kind == 'sphere':
            sphere = (self._element_frames()[0][element][:3, 3].copy(), item.radius)
        elif item.kind == 'box':
            box = (self._element_frames()[0][element], 0.5 * np.asarray(item.size))
        return PairSide(self.shape(element, exact), lambda: self.shape(element, True),
                        bool(self.is_mesh[element]) and not exact, sphere, box)

    # --- self-collision -----------------------------------------------------------------

    @property
    def self_element_pairs(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the checked element pairs as two index arrays (P,), (P,)."""
        return self._self_i, self._self_j

    def pair_bounds(self, T_links: np.ndarray) -> np.ndarray:
        """Return bounding-sphere gaps of the checked element pairs: (P,), or (K, P)."""
        centres = self.element_sphere_centres(T_links)
        i, j = self._self_i, self._self_j
        return (norms(centres[..., i, :] - centres[..., j, :]) - self.element_radii[i]
                - self.element_radii[j])

    def self_proximities(self, q: np.ndarray, cutoff: float) -> List[Proximity]:
        """Return nearest points of checked link pairs closer than ``cutoff`` [m] (hulls)."""
        T_links = self.pose(q)
        q = np.asarray(q, float)
        best: Dict[Tuple[int, int], Proximity] = {}
        candidates = np.nonzero(self.pair_bounds(T_links) < cutoff)[0]
        candidates = candidates[~self._pair_memo.beyond(q, candidates, cutoff)]
        for k in candidates.tolist():
            i, j = self._self_i[k], self._self_j[k]
            distance, p_a, p_b, penetrating = nearest_points(self.side(i), self.side(j))
            self._pair_memo.store(q, k, distance)
            key = (self.elements[i].link, self.elements[j].link)
            if distance < cutoff and (key not in best or distance < best[key].distance):
                best[key] = Proximity(key[0], key[1], distance, p_a, p_b, penetrating)
        return list(best.values())

    def self_collides(self, q: np.ndarray, exact: bool = True, candidates=None) -> bool:
        """Return True when two checked links touch at ``q``.

        ``candidates``: indices of the element pairs to test, when a batched broad phase
        already chose them (default: those whose bounding spheres touch).
        """
        T_links = self.pose(q)
        if candidates is None:
            candidates = np.nonzero(self.pair_bounds(T_links) < 1e-9)[0]
        return any(touches(self.side(self._self_i[k], exact), self.side(self._self_j[k], exact))
                   for k in np.asarray(candidates, dtype=int).tolist())

    def pair_distance(self, pair: int) -> float:
        """Return the distance of checked element pair ``pair``'s hulls at the posed q.

        Where the hulls touch or nearly, the exact meshes'. <= 0 in contact.
        """
        return separation(self.side(self._self_i[pair]), self.side(self._self_j[pair]))

    # --- extent -------------------------------------------------------------------------

    def reach_radius(self) -> float:
        """Return the radius [m] about the root's origin holding the robot in any q.

        An upper bound from the chain lengths.
        """
        if not len(self.elements):
            return 0.0
        roots = self.model.root_distances()[self.element_links]
        return float(np.max(roots + np.linalg.norm(self.element_centres, axis=1)
                            + self.element_radii))

    def link_bounding_radii(self) -> np.ndarray:
        """Return per link the radius about its origin holding all its geometry (L,)."""
        radii = np.zeros(len(self.model.link_names))
        for element in self.elements:
            reach = np.linalg.norm(element.centre_link) + element.radius
            radii[element.link] = max(radii[element.link], reach)
        return radii


def _hull_vertices(elements) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the vertices of mesh and box elements' convex hulls in their link frames.

    Element after element (H, 3), with each element's first vertex and count (E,) (0: a
    sphere or cylinder): the verification bounds their distances to boxes with them.
    """
    vertices, counts = [], []
    for element in elements:
        key = shape_key(element)
        if element.kind == 'mesh':
            local = load_convex_hull(key[4], key[5])[0]
        elif element.kind == 'box':
            local = 0.5 * np.asarray(element.size, float) * np.array(
                list(itertools.product((-1.0, 1.0), repeat=3)))
        else:
            local = np.zeros((0, 3))
        T = element.T_link_geometry
        vertices.append(local @ T[:3, :3].T + T[:3, 3])
        counts.append(len(local))
    counts = np.array(counts, dtype=np.int64)
    return (np.ascontiguousarray(np.vstack(vertices) if vertices else np.zeros((0, 3))),
            np.cumsum(counts) - counts, counts)


def _link_elements(model: RobotModel) -> List[LinkElement]:
    """Return every collision element as FCL objects of its own sharing the cached geometry."""
    elements = []
    for element in model.collision_elements:
        convex, exact, centre, radius = element_geometry(*shape_key(element))
        T = element.T_link_geometry
        elements.append(LinkElement(
            model.link_index(element.link), T, fcl.CollisionObject(convex),
            fcl.CollisionObject(exact), T[:3, :3] @ centre + T[:3, 3], radius))
    return elements


def _sample_self_pairs(geometry: RobotGeometry, disabled_pairs, samples: int, seed: int):
    """Return the link pairs to check: not disabled, not adjacent, not always touching."""
    model = geometry.model
    links = sorted(set(geometry.element_links.tolist()))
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
        geometry.pose(rng.uniform(low, high))
        for a, b in candidates:
            if any(touches(geometry.side(i, True), geometry.side(j, True))
                   for i in np.nonzero(geometry.element_links == a)[0]
                   for j in np.nonzero(geometry.element_links == b)[0]):
                contacts[(a, b)] += 1
    return [pair for pair in candidates if contacts[pair] < samples]
