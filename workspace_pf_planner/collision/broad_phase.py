# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Lower bounds of element-obstacle distances without FCL: the broad phase.

Vocabulary: a *bound* is a lower bound of a distance [m], never more than the distance FCL
would measure. ``BroadPhase.obstacle_bounds`` gives element-obstacle bounds at K link poses,
``BroadPhase.posed_obstacle_bounds`` the same at the robot's current pose (cached), and
``RobotGeometry.pair_bounds`` the checked element pairs'. Columns are the *active*
obstacles: those the robot can reach at all.
"""

from typing import Sequence

import numpy as np

from .. import kernels
from .distances import frame_arrays, signed_distances_to_obstacles
from .robot_geometry import RobotGeometry
from .shapes import Obstacle
from .sphere_sets import norms

# Obstacles farther than this beyond the robot's reach are never queried [m] (more than any
# influence distance, padding or refinement distance in use).
_CULL_MARGIN = 1.0


class BroadPhase:
    """Staged bounds of element-obstacle distances, refined only as far as a query asks.

    Three stages, each only where the previous one leaves a bound under the query's
    ``refine_below`` (a collision check needs 0, a repulsion its influence distance):
    element bounding spheres against obstacle bounding spheres, then against the exact
    obstacle shapes, then (with ``covers``) the element's cover spheres against them (mesh
    obstacles keep their bounding sphere). The cost follows the elements near obstacles.
    """

    def __init__(self, robot: RobotGeometry, obstacles: Sequence[Obstacle],
                 centres: np.ndarray, radii: np.ndarray):
        """Choose the active obstacles and measure the fixed elements' bounds once.

        Args:
            robot: the robot geometry (posed by the queries' callers).
            obstacles: the world's obstacles (O).
            centres: their world bounding-sphere centres (O, 3).
            radii: their bounding-sphere radii (O,).
        """
        self.robot = robot
        self._obstacles = tuple(obstacles)
        self._centres = centres
        self._radii = radii
        # The root link is fixed in the world: obstacles out of reach are never queried.
        reach = robot.reach_radius() + _CULL_MARGIN
        self.active = np.nonzero(norms(centres) - radii < reach)[0]
        self.active_centres = centres[self.active]
        self.active_radii = radii[self.active]
        self.active_mesh = np.array([self._obstacles[o].kind == 'mesh' for o in self.active],
                                    dtype=bool)
        self._shapes = self._analytic_shapes()
        self._near_key = None
        self._posed_stamp = -1
        self._posed_refined = -np.inf
        self._posed_covered = False
        # Elements on links no planned joint moves (the base) are bounded once, as far as
        # the cover spheres go.
        moves = (robot.element_levers > 0.0).any(axis=0)
        self.fixed_elements = np.nonzero(~moves)[0]
        self._fixed_bounds = None
        self.moving_elements = np.arange(len(moves))
        if len(self.fixed_elements):
            model = robot.model
            rest = model.link_pose_batch(np.zeros((1, model.dof)))
            self._fixed_bounds = self.obstacle_bounds(rest, np.inf)[0, self.fixed_elements]
            self.moving_elements = np.nonzero(moves)[0]

    def obstacle_bounds(self, poses: np.ndarray, refine_below: float, covers: bool = True
                        ) -> np.ndarray:
        """Return bounds (K, E, A) of element-obstacle distances at K poses (K, L, 4, 4)."""
        robot = self.robot
        K = len(poses)
        centres = robot.element_sphere_centres(poses)
        bounds = (norms(centres[:, :, None, :] - self.active_centres[None, None])
                  - robot.element_radii[None, :, None] - self.active_radii[None, None, :])
        moving = self.moving_elements
        if self._fixed_bounds is not None:
            bounds[:, self.fixed_elements] = self._fixed_bounds
        near = bounds[:, moving]
        obstacles = np.nonzero((near < refine_below).any(axis=(0, 1)))[0]
        if not len(obstacles):
            return bounds
        shapes = self._near_shapes(self.active[obstacles])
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
        bounds[:, moving] = near
        return bounds

    def posed_obstacle_bounds(self, refine_below: float, covers: bool = True) -> np.ndarray:
        """Return ``obstacle_bounds`` (E, A) at the robot's current pose, cached for it.

        A later query at that pose asking for no more refinement reuses them.
        """
        robot = self.robot
        if self._posed_stamp == robot.pose_stamp and self._posed_refined >= refine_below and \
                (self._posed_covered or not covers):
            return self._posed_cache.copy()
        bounds = self.obstacle_bounds(robot.link_poses[None], refine_below, covers)[0]
        self._posed_cache, self._posed_stamp = bounds, robot.pose_stamp
        self._posed_refined, self._posed_covered = refine_below, covers
        return bounds.copy()

    def _near_shapes(self, near: np.ndarray):
        """Return the analytic shapes of the obstacles ``near`` (indices), numbered from 0."""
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

    def _analytic_shapes(self):
        """Return the obstacles grouped by kind for ``signed_distances_to_obstacles``."""
        obstacles = self._obstacles

        def frames(indices):
            T = np.array([obstacles[i].T_world_obstacle for i in indices]).reshape(-1, 4, 4)
            return T[:, :3, :3], T[:, :3, 3]
        kinds = [o.kind for o in obstacles]
        box = [i for i, k in enumerate(kinds) if k == 'box']
        cylinder = [i for i, k in enumerate(kinds) if k == 'cylinder']
        # Spheres exactly; meshes by their bounding spheres (a lower bound of the distance).
        sphere = [i for i, k in enumerate(kinds) if k in ('sphere', 'mesh')]
        R_box, t_box = frames(box)
        R_cyl, t_cyl = frames(cylinder)
        half = np.array([obstacles[i].size for i in box], float).reshape(-1, 3) / 2.0
        return (len(kinds),
                (np.array(box, dtype=int), *frame_arrays(R_box, t_box), half),
                (np.array(cylinder, dtype=int), *frame_arrays(R_cyl, t_cyl),
                 np.array([obstacles[i].radius for i in cylinder], float),
                 np.array([obstacles[i].length for i in cylinder], float) / 2.0),
                (np.array(sphere, dtype=int), self._centres[sphere],
                 np.array([obstacles[i].radius if obstacles[i].kind == 'sphere'
                           else self._radii[i] for i in sphere], float)))


def kernel_obstacle_arrays(obstacles: Sequence[Obstacle], active: np.ndarray):
    """Return the active obstacles as the sphere kernels take them (``kernels.BOX`` ...).

    Kinds (A,) (-1: a mesh, which FCL measures), rotations (A, 3, 3), translations (A, 3),
    sizes (A, 3): half extents, (radius, half length, 0), (radius, 0, 0).
    """
    kinds = np.full(len(active), -1, dtype=np.int64)
    sizes = np.zeros((len(active), 3))
    T = np.array([obstacles[o].T_world_obstacle for o in active]).reshape(-1, 4, 4)
    for column, o in enumerate(active.tolist()):
        item = obstacles[o]
        if item.kind == 'box':
            kinds[column], sizes[column] = kernels.BOX, 0.5 * np.asarray(item.size, float)
        elif item.kind == 'cylinder':
            kinds[column] = kernels.CYLINDER
            sizes[column, :2] = item.radius, 0.5 * item.length
        elif item.kind == 'sphere':
            kinds[column], sizes[column, 0] = kernels.SPHERE, item.radius
    return (kinds, np.ascontiguousarray(T[:, :3, :3]), np.ascontiguousarray(T[:, :3, 3]),
            sizes)
