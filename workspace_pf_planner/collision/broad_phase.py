# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Lower bounds of element-obstacle distances without FCL: the broad phase.

Vocabulary: a *bound* is a lower bound of a distance [m], never more than the distance FCL
would measure. ``BroadPhase.obstacle_bounds`` gives element-obstacle bounds at K link poses,
``BroadPhase.posed_near_bounds`` those within reach at the robot's current pose, and
``RobotGeometry.pair_bounds`` the checked element pairs'. Columns are the *active*
obstacles: those the robot can reach at all.
"""

from typing import Optional, Sequence, Tuple

import numpy as np

from .. import kernels
from .robot_geometry import RobotGeometry
from .shapes import Obstacle
from .sphere_sets import norms

# Obstacles farther than this beyond the robot's reach are never queried [m] (more than any
# influence distance, padding or refinement distance in use).
_CULL_MARGIN = 1.0
# The obstacle grid's cell edge [m], and the bounding radius past which an obstacle is listed
# apart (always looked at) rather than in every cell its box overlaps [m].
_GRID_CELL = 0.1
_GRID_LARGE = 0.25


class BroadPhase:
    """Staged bounds of element-obstacle distances, refined only as far as a query asks.

    Three stages, each only where the previous one leaves a bound under the query's
    ``refine_below`` (a collision check needs 0, a repulsion its influence distance):
    element bounding spheres against obstacle bounding spheres, then against the exact
    obstacle shapes, then (with ``covers``) the element's cover spheres against them (mesh
    obstacles keep their bounding sphere); the pairs ``open_entries`` and ``open_chords``
    would leave open, the element's convex hull vertices against a box. The cost follows
    the elements near obstacles.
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
        # The root link is fixed in the world: obstacles out of reach are never queried.
        reach = robot.reach_radius() + _CULL_MARGIN
        self.active = np.nonzero(norms(centres) - radii < reach)[0]
        self.active_centres = centres[self.active]
        self.active_radii = radii[self.active]
        self.active_mesh = np.array([self._obstacles[o].kind == 'mesh' for o in self.active],
                                    dtype=bool)
        # The active obstacles and the robot's cover spheres as the compiled bounds take them.
        self.kernel_obstacles = kernels.Obstacles(
            *kernel_obstacle_arrays(self._obstacles, self.active), self.active_centres,
            self.active_radii)
        # Which obstacles are near a point (a cloud's thousands of boxes, mostly far).
        self.grid = obstacle_grid(self.active_centres, self.active_radii,
                                  boxes=bounding_boxes(self.kernel_obstacles))
        # Elements on links no planned joint moves (the base) are bounded once, as far as
        # the cover spheres go.
        moves = (robot.element_levers > 0.0).any(axis=0)
        self.fixed_elements = np.nonzero(~moves)[0]
        self.moving_elements = np.nonzero(moves)[0]
        self.covers = kernels.ElementCovers(
            robot.element_links, robot.element_centres, robot.element_radii, moves,
            robot.cover_starts, robot.cover_counts, robot.cover_links, robot.cover_centres,
            robot.cover_radii, robot.hull_starts, robot.hull_counts, robot.hull_vertices)
        self._fixed_bounds = np.zeros((len(moves), len(self.active)))
        if len(self.fixed_elements):
            rest = robot.model.link_pose_batch(np.zeros((1, robot.model.dof)))
            # Measured for the fixed elements only (marked as the moving ones here); the
            # others keep the zeros they are passed, which no query reads.
            self._fixed_bounds = kernels.obstacle_bounds(
                rest, self.covers._replace(moves=~moves), self.kernel_obstacles,
                self._fixed_bounds, np.inf, True)[0]

    def obstacle_bounds(self, poses: np.ndarray, refine_below: float, covers: bool = True
                        ) -> np.ndarray:
        """Return bounds (K, E, A) of element-obstacle distances at K poses (K, L, 4, 4).

        Each pair is refined only while its bound is below ``refine_below`` [m]
        (``kernels.obstacle_bounds``).
        """
        return kernels.obstacle_bounds(np.ascontiguousarray(poses, dtype=float), self.covers,
                                       self.kernel_obstacles, self._fixed_bounds,
                                       float(refine_below), bool(covers))

    def open_entries(self, poses: np.ndarray, refine_below: float, speed: np.ndarray,
                     growth: np.ndarray, scale: float, span: float):
        """Return the element-obstacle entries neighbouring poses leave open, and fractions.

        ``kernels.open_obstacle_entries`` on ``obstacle_bounds(poses, refine_below)``'s bounds
        without building them: entries e A + a (A active obstacles), fractions (K, C).
        """
        return kernels.open_obstacle_entries(
            np.ascontiguousarray(poses, dtype=float), self.covers, self.kernel_obstacles,
            self.grid, self._fixed_bounds, float(refine_below), speed, growth, float(scale),
            float(span))

    def open_chords(self, poses: np.ndarray, refine_below: float, ahead, behind,
                    scale: float) -> Tuple[np.ndarray, np.ndarray]:
        """Return the (chord, entry) pairs between consecutive poses that bounds leave open.

        ``kernels.open_obstacle_chords`` on ``obstacle_bounds(poses, refine_below)``'s bounds
        without building them; ``ahead`` and ``behind`` are (speed, growth) per chord.
        """
        return kernels.open_obstacle_chords(
            np.ascontiguousarray(poses, dtype=float), self.covers, self.kernel_obstacles,
            self.grid, self._fixed_bounds, float(refine_below), *ahead, *behind, float(scale))

    def posed_near_bounds(self, reach: np.ndarray, refine_below: float, covers: bool = True
                          ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the pairs of ``obstacle_bounds`` at the robot's current pose within reach.

        ``reach`` (E,) [m] per element; the pairs whose bound is at most it, as elements,
        columns and bounds (``kernels.near_obstacle_bounds``: no (E, A) array).
        """
        return kernels.near_obstacle_bounds(
            self.robot.link_poses[None], self.covers, self.kernel_obstacles, self.grid,
            self._fixed_bounds, float(refine_below), bool(covers),
            np.ascontiguousarray(reach, dtype=float))


def obstacle_grid(centres: np.ndarray, radii: np.ndarray, large: float = _GRID_LARGE,
                  boxes: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> kernels.ObstacleGrid:
    """Return the ``kernels.ObstacleGrid`` of obstacles' bounding spheres (O, 3), (O,) [m].

    ``boxes``: their world-axes bounding boxes (lower, upper corners (O, 3)), tighter than
    the spheres' (default: the spheres' boxes). Spheres over ``large`` [m] are listed apart
    (negative: all of them, so that a lookup looks at every obstacle).
    """
    centres = np.ascontiguousarray(centres, dtype=float).reshape(-1, 3)
    radii = np.ascontiguousarray(radii, dtype=float)
    lows, highs = (centres - radii[:, None], centres + radii[:, None]) if boxes is None \
        else boxes
    lows, highs = np.ascontiguousarray(lows, dtype=float), np.ascontiguousarray(highs, float)
    origin, shape, starts, members, listed = kernels.build_obstacle_grid(
        lows, highs, radii, _GRID_CELL, float(large))
    return kernels.ObstacleGrid(origin, _GRID_CELL, shape, starts, members, listed, lows,
                                highs)


def bounding_boxes(obstacles: kernels.Obstacles) -> Tuple[np.ndarray, np.ndarray]:
    """Return world-axes boxes (lower, upper corners (A, 3)) holding the obstacles.

    Each is the obstacle's own box (a box's corners, a cylinder's rims) within its bounding
    sphere's (meshes keep the sphere's): a thin slab's is far smaller than its sphere's.
    """
    centres, radii = obstacles.bound_centres, obstacles.bound_radii
    half = np.repeat(radii[:, None], 3, axis=1)
    R, sizes, kinds = obstacles.rotations, obstacles.sizes, obstacles.kinds
    boxes = kinds == kernels.BOX
    half[boxes] = np.einsum('aij,aj->ai', np.abs(R[boxes]), sizes[boxes])
    cylinders = kinds == kernels.CYLINDER
    axis = R[cylinders][:, :, 2]  # the cylinders' axes in the world frame
    half[cylinders] = (sizes[cylinders, :1] * np.sqrt(np.clip(1.0 - axis ** 2, 0.0, 1.0))
                       + sizes[cylinders, 1:2] * np.abs(axis))
    translations = np.where((kinds >= 0)[:, None], obstacles.translations, centres)
    # A nanometre more: the rounding of the corners never takes a surface point out.
    half += 1e-9
    return (np.maximum(translations - half, centres - radii[:, None] - 1e-9),
            np.minimum(translations + half, centres + radii[:, None] + 1e-9))


def kernel_obstacle_arrays(obstacles: Sequence[Obstacle], active: np.ndarray):
    """Return the active obstacles as the sphere kernels take them (``kernels.BOX`` ...).

    Kinds (A,) (-1: a mesh, which FCL measures), rotations (A, 3, 3), translations (A, 3),
    sizes (A, 3): half extents, (radius, half length, 0), (radius, 0, 0).
    """
    kinds = np.full(len(active), -1, dtype=np.int64)
    sizes = np.zeros((len(active), 3))
    T = np.array([obstacles[o].T_world_obstacle for o in active]).reshape(-1, 4, 4)
    # Boxes in one pass (a cloud's thousands), the other kinds one by one.
    names = np.array([obstacles[o].kind for o in active.tolist()], dtype=object)
    boxes = np.flatnonzero(names == 'box')
    kinds[boxes] = kernels.BOX
    sizes[boxes] = 0.5 * np.array([obstacles[o].size for o in active[boxes].tolist()],
                                  float).reshape(-1, 3)
    for column in np.flatnonzero(names != 'box').tolist():
        item = obstacles[int(active[column])]
        if item.kind == 'cylinder':
            kinds[column] = kernels.CYLINDER
            sizes[column, :2] = item.radius, 0.5 * item.length
        elif item.kind == 'sphere':
            kinds[column], sizes[column, 0] = kernels.SPHERE, item.radius
    return (kinds, np.ascontiguousarray(T[:, :3, :3]), np.ascontiguousarray(T[:, :3, 3]),
            sizes)
