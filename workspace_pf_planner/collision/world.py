# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A robot's geometry among fixed obstacles: collision checks, distances and clearance."""

import collections
from typing import List, Optional, Sequence, Tuple

import fcl
import numpy as np

from .. import kernels
from ..exceptions import InputError
from .broad_phase import BroadPhase
from .distances import nearest_points, PairSide, separation, touches
from .proximity import Proximity, ProximityQueries, SphereProximities
from .robot_geometry import RobotGeometry
from .shapes import Obstacle, obstacle_bounds, obstacle_object, shape_key

# The verification's distance bounds are refined up to this [m]: farther pairs keep the
# cheaper bound, more than a conservative-advancement step needs.
_REFINE_WITHIN = 0.1


class CollisionWorld:
    """A robot's geometry and a fixed set of obstacles: distances and collision checks.

    Obstacles are culled with bounding spheres before any FCL call (``BroadPhase``), so the
    cost follows the obstacles near the robot, not their number.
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
        # FCL objects are built when a query first needs one: the bounds settle most pairs.
        self.obstacle_objects = BuiltOnce(len(self.obstacles), lambda o: obstacle_object(
            shape_key(self.obstacles[o]), self.obstacles[o].T_world_obstacle.tobytes())[0])
        self.obstacle_sides = BuiltOnce(len(self.obstacles), lambda o: _obstacle_side(
            self.obstacles[o], self.obstacle_objects[o]))
        self.broad_phase = BroadPhase(robot, self.obstacles, *obstacle_bounds(self.obstacles))
        self._active = self.broad_phase.active
        # The fitted spheres and the active obstacles as the compiled kernels take them.
        self.kernel_obstacles = self.broad_phase.kernel_obstacles
        self.kernel_spheres = kernels.Spheres(
            robot.element_links, robot.element_centres, robot.element_radii,
            self.broad_phase.moving_elements, robot.sphere_starts, robot.sphere_counts,
            robot.sphere_links, robot.sphere_local, robot.sphere_radii, robot.sphere_deviation,
            *robot.self_element_pairs)
        # One probe moved to each point: python-fcl keeps a few bytes of every object built.
        self._point_probe = fcl.CollisionObject(fcl.Sphere(1e-6))
        self.proximities = ProximityQueries(self)

    @property
    def active_obstacles(self) -> np.ndarray:
        """Return the indices of the obstacles the robot can reach (plus a margin)."""
        return self._active

    @property
    def has_mesh_obstacles(self) -> bool:
        """Return True when an active obstacle is a mesh (its distances come from FCL)."""
        return bool(self.broad_phase.active_mesh.any())

    @property
    def obstacle_names(self) -> Tuple[str, ...]:
        """Return the names of the obstacles, in index order."""
        return tuple(o.name for o in self.obstacles)

    @property
    def fixed_elements(self) -> np.ndarray:
        """Return the elements no planned joint moves (bounded once, never repelled)."""
        return self.broad_phase.fixed_elements

    def point_side(self, p_world: np.ndarray) -> PairSide:
        """Return a point as one side of a pair query (a tiny FCL sphere moved there)."""
        self._point_probe.setTranslation(p_world)
        return PairSide(self._point_probe, lambda: self._point_probe, False, (p_world, 0.0))

    # --- distances ----------------------------------------------------------------------

    def element_obstacle_nearest(self, element: int, obstacle: int, exact: bool = False):
        """Return the signed distance and nearest points (link's, obstacle's) of a pair.

        At the posed configuration, on the element's convex hull (the exact mesh where it
        touches) or, with ``exact``, its exact shape; and whether they penetrate.
        """
        return nearest_points(self.robot.side(element, exact), self.obstacle_sides[obstacle],
                              b_is_mesh=self.obstacles[obstacle].kind == 'mesh')

    def obstacle_distance(self, element: int, obstacle: int) -> float:
        """Return the distance of an element's hull to an obstacle at the posed q.

        Where the hull touches or nearly, the exact mesh's. <= 0 in contact.
        """
        return separation(self.robot.side(element), self.obstacle_sides[obstacle])

    def obstacle_proximities(self, q: np.ndarray, cutoff: np.ndarray) -> List[Proximity]:
        """Return link-obstacle nearest points within ``cutoff`` (see ProximityQueries)."""
        return self.proximities.obstacle_proximities(q, cutoff)

    def mesh_obstacle_proximities(self, cutoff: np.ndarray) -> Tuple[SphereProximities, bool]:
        """Return mesh obstacles' nearest points at the posed q (see ProximityQueries)."""
        return self.proximities.mesh_obstacle_proximities(cutoff)

    def point_proximities(self, p_world: np.ndarray, cutoff: np.ndarray,
                          meshes_only: bool = False):
        """Return obstacles within ``cutoff`` of a point (see ProximityQueries)."""
        return self.proximities.point_proximities(p_world, cutoff, meshes_only)

    def contact_bounds(self, q: np.ndarray, reach: np.ndarray):
        """Return bounds, without FCL, of the distances a motion from ``q`` may close [m].

        The element-obstacle pairs whose bound is at most ``reach`` (E,) [m] of their
        element (cover spheres against the exact shapes where near; the others cannot
        close), as elements, columns of ``active_obstacles`` and bounds; and the checked
        element pairs' bounds (P,). ``obstacle_distance`` and ``RobotGeometry.pair_distance``
        measure any of them.
        """
        robot = self.robot
        T_links = robot.pose(q)
        elements, columns, bounds = self.broad_phase.posed_near_bounds(reach, _REFINE_WITHIN)
        pair_bounds = robot.pair_bounds(T_links) if robot.self_collision else np.zeros(0)
        return elements, columns, bounds, pair_bounds

    def batch_contact_bounds(self, poses: np.ndarray, refine_below: float
                             ) -> Tuple[np.ndarray, np.ndarray]:
        """Return ``contact_bounds`` at K link poses (K, L, 4, 4): (K, E, A) and (K, P).

        The element-obstacle bounds are refined only below ``refine_below``.
        """
        robot = self.robot
        bounds = self.broad_phase.obstacle_bounds(poses, refine_below)
        pair_bounds = robot.pair_bounds(poses) if robot.self_collision else \
            np.zeros((len(poses), 0))
        return bounds, pair_bounds

    def clearance(self, q: np.ndarray, exact: bool = True, cutoff: float = np.inf,
                  chunk: int = 256) -> float:
        """Return the smallest robot-obstacle distance at ``q`` (n,) or over (K, n) [m].

        Negative when penetrating; distances above ``cutoff`` are reported as ``cutoff`` (inf:
        no limit), and obstacles out of the robot's reach as inf. FCL measures pairs in the
        order of their bounds until the next bound is no smaller than the best distance.
        """
        best = float(cutoff)
        if not len(self._active):
            return best
        configurations = np.asarray(q, float).reshape(-1, self.model.dof)
        for begin in range(0, len(configurations), chunk):
            block = configurations[begin:begin + chunk]
            poses = self.model.link_pose_batch(block)
            bounds = self.broad_phase.obstacle_bounds(poses, _REFINE_WITHIN)
            elements = self.robot.element_poses(poses)  # one batch, not one per pose
            posed = -1
            if best > _REFINE_WITHIN and bounds.size:
                # Far from everything, the unrefined bounds (bounding spheres) are loose, and
                # hundreds of obstacles (a cloud's boxes) would each be measured by FCL at
                # every pose: the nearest-bounded pair's distance bounds the answer, and
                # bounds refined up to it leave only the pairs that can be nearer.
                k, e, o = np.unravel_index(int(np.argmin(bounds)), bounds.shape)
                self.robot.pose(block[k], poses[k], (elements[0][k], elements[1][k]))
                posed = k
                best = min(best, self.element_obstacle_nearest(
                    int(e), int(self._active[o]), exact)[0])
                if best > _REFINE_WITHIN:
                    bounds = self.broad_phase.obstacle_bounds(poses, best)
            # Only pairs bounded under the best distance so far can be nearer: sort those.
            candidates = np.flatnonzero(bounds < best)
            order = candidates[np.argsort(bounds.ravel()[candidates], kind='stable')]
            for flat in order.tolist():
                k, rest = divmod(flat, bounds.shape[1] * bounds.shape[2])
                e, o = divmod(rest, bounds.shape[2])
                if bounds[k, e, o] >= best:
                    break
                if k != posed:
                    self.robot.pose(block[k], poses[k], (elements[0][k], elements[1][k]))
                    posed = k
                best = min(best, self.element_obstacle_nearest(
                    e, int(self._active[o]), exact)[0])
        return best

    # --- checks -------------------------------------------------------------------------

    def in_collision(self, q: np.ndarray, exact: bool = True) -> bool:
        """Return True when the robot at ``q`` touches an obstacle or itself.

        Args:
            q: planned configuration.
            exact: check the exact link meshes (True) or their convex hulls (the search's
                check, screened on the fitted spheres: ``first_collision``).

        The exact check's pairs are screened by rigorous bounds (bounding spheres, then the
        cover spheres, whose union contains every triangle of the link), not by the fitted
        spheres, whose deviation is measured on samples of the surface.
        """
        if not exact:
            return self.first_collision(np.asarray(q, float)[None], False) == 0
        self.robot.pose(q)
        elements, columns, _ = self.broad_phase.posed_near_bounds(
            np.zeros(len(self.robot.element_links)), 0.0)
        return self._touching(q, (elements, self._active[columns]), self.robot.self_collision,
                              True, None)

    def sphere_contact(self, q: np.ndarray, elements: np.ndarray, columns: np.ndarray,
                       self_pairs: np.ndarray) -> bool:
        """Return whether the pairs the fitted spheres could not clear touch at ``q``.

        ``elements``/``columns``: element-obstacle pairs (columns index
        ``active_obstacles``); ``self_pairs``: checked element pairs. Convex hulls, the
        exact mesh where a hull touches, as ``in_collision(exact=False)``.
        """
        if not len(elements) and not len(self_pairs):
            return False
        self.robot.pose(q)
        return self._touching(q, (elements, self._active[columns]), bool(len(self_pairs)),
                              False, self_pairs)

    def first_collision(self, configurations: np.ndarray, exact: bool = True,
                        padding: float = 0.0) -> int:
        """Return the index of the first configuration (in order) in collision, or -1.

        With a ``padding`` [m], coming closer than it to an obstacle counts as collision.

        The search's check (convex hulls, ``exact`` False): the fitted spheres clear most
        pairs in one compiled pass over the configurations (``kernels.first_sphere_contact``);
        FCL decides the pairs of a configuration that they cannot clear, and the pass resumes
        after it. With ``exact``, each configuration gets ``in_collision``'s rigorous check.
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
                self.broad_phase.covers, self.kernel_obstacles, self.broad_phase.grid,
                float(padding), check_self)
            if k < 0:
                return -1
            robot.pose(Q[k])
            if self._touching(Q[k], (elements, self._active[columns]), check_self, exact,
                              pairs, padding):
                return k
            start = k + 1
        return -1

    def _touching(self, q, obstacle_pairs, check_self: bool, exact: bool,
                  self_candidates: Optional[np.ndarray], padding: float = 0.0) -> bool:
        """Return whether FCL finds contact among the pairs the bounds left, at the posed q.

        ``obstacle_pairs`` are (elements, obstacles) index arrays; ``self_candidates`` the
        checked element pairs to test (None: those whose bounding spheres touch). With a
        ``padding``, an obstacle pair closer than it counts as touching (on the hulls).
        """
        for e, o in zip(*(index.tolist() for index in obstacle_pairs)):
            if padding > 0.0:
                if self.obstacle_distance(e, o) <= padding:
                    return True
            elif touches(self.robot.side(e, exact), self.obstacle_sides[o]):
                return True
        return check_self and self.robot.self_collides(q, exact, self_candidates)


class BuiltOnce(Sequence):
    """A sequence whose items are built on first access (by index), then kept."""

    def __init__(self, count: int, build):
        """Hold ``count`` items; ``build(i)`` makes item i."""
        self._items = [None] * count
        self._build = build

    def __len__(self) -> int:
        """Return the number of items."""
        return len(self._items)

    def __getitem__(self, index):
        """Return item ``index`` (an integer), building it the first time."""
        item = self._items[index]
        if item is None:
            item = self._items[index] = self._build(index)
        return item


def _obstacle_side(obstacle: Obstacle, obj: fcl.CollisionObject) -> PairSide:
    """Return an obstacle (always exact, never moved) as one side of a pair query."""
    T = obstacle.T_world_obstacle
    sphere = (T[:3, 3], obstacle.radius) if obstacle.kind == 'sphere' else None
    box = (T, 0.5 * np.asarray(obstacle.size)) if obstacle.kind == 'box' else None
    return PairSide(obj, lambda: obj, False, sphere, box)
