# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A point cloud as obstacles: voxel-filtered, robot removed, merged into boxes.

Each occupied cell holds a box about its points (to a tenth of the cell; an end tenth of one or
two points beside a fuller one, a noise tail, left to the margin), which the collision
world and the compiled kernels take as an obstacle; a box the cell's size would inflate a
surface by up to a cell, enough to put a grasp's fingers into the object they hold. Thousands
of cells as thousands of obstacles make every repulsion and broad-phase query as many columns
wide, so neighbouring cells' boxes are merged first, along z, then y, then x, while the
merged box reaches at most a tolerance past them: a sensed wall or shelf board becomes a few
thin slabs. ``merge_cells`` merges whole cells instead (boxes holding exactly the cells).
The grid is turned about the planning frame's z to line up with the cloud's walls
(``grid_alignment``): a wall turned away from the grid's axes would cross the cells as a
staircase that no such merge joins.
"""

from dataclasses import dataclass, field
import math
from typing import Optional, Tuple

import numpy as np

from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import Obstacle
from ..exceptions import InputError
from ..kernels.voxels import merge_along, SLICES
from ..model.transforms import pose_matrix
from .grid_alignment import grid_pose
from .self_filter import SelfFilter
from .voxel_filter import VoxelGrid

# Beyond the robot's reach, cells are kept this much farther [m] (they can still repel a link
# near its limit of reach).
_REACH_MARGIN = 0.1
# Boxes reach this far [m] past the points they hold by default: the surface between samples
# a few millimetres apart, and the sensor noise the samples do not show.
POINT_MARGIN = 0.003
# Merged boxes reach at most this far [m] past the boxes of the cells they merge by default.
MERGE_TOLERANCE = 0.007


@dataclass(frozen=True)
class CloudLayer:
    """The obstacles a cloud gives, in the planning frame."""

    grid: VoxelGrid  # in the grid's frame: the planning frame turned by ``rotation``
    cells: np.ndarray  # (K,) int64: the occupied cells kept, sorted flat indices
    box_centres: np.ndarray  # (B, 3) [m]: the merged boxes' centres, in the planning frame
    box_half_extents: np.ndarray  # (B, 3) [m]: their half extents along the grid's axes
    points_in: int  # points the cloud held (non-finite ones included)
    removed_on_robot: int  # occupied cells taken for the robot itself
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # (3, 3): grid axes

    @property
    def grid_yaw(self) -> float:
        """Return the grid's turn about the planning frame's z [rad]."""
        return math.atan2(self.rotation[1, 0], self.rotation[0, 0])

    @property
    def cell_centres(self) -> np.ndarray:
        """Return the kept cells' centres (K, 3) [m] in the planning frame."""
        return self.grid.centres(self.cells) @ self.rotation.T

    def obstacles(self, prefix: str = 'pointcloud', kind: str = 'box') -> Tuple[Obstacle, ...]:
        """Return the layer as obstacles named ``prefix/<i>``.

        Args:
            prefix: the names' prefix (the names must not clash with the scene's).
            kind: 'box' (the merged boxes) or 'sphere' (one per cell, through its corners).
        """
        if kind == 'sphere':
            radius = self.grid.half_diagonal
            return tuple(Obstacle(f'{prefix}/{i}', 'sphere', _translation(c), radius=radius)
                         for i, c in enumerate(self.cell_centres))
        if kind != 'box':
            raise InputError(f'a cloud layer is boxes or spheres, not {kind!r}')
        # The poses in one array and the sizes as plain floats: thousands of boxes.
        poses = np.tile(np.eye(4), (len(self.box_centres), 1, 1))
        poses[:, :3, :3] = self.rotation
        poses[:, :3, 3] = self.box_centres
        return tuple(Obstacle(f'{prefix}/{i}', 'box', T, size=tuple(size))
                     for i, (T, size) in enumerate(zip(poses,
                                                       (2.0 * self.box_half_extents).tolist())))


class CloudIntake:
    """Turn clouds into ``CloudLayer``s for one robot: the grid is built once."""

    def __init__(self, robot: RobotGeometry, voxel_size: float = 0.02,
                 self_filter_padding: float = 0.02, reach: Optional[float] = None,
                 point_margin: float = POINT_MARGIN,
                 merge_tolerance: float = MERGE_TOLERANCE, grid_yaw: Optional[float] = None):
        """Size the grid to the robot's reach.

        Args:
            robot: the robot's geometry (its root link is the planning frame's origin).
            voxel_size: the cells' edge [m].
            self_filter_padding: [m] a cell whose points come within this of a link is taken
                for the robot (unless the previous layer held it: ``take``).
            reach: radius [m] about the root beyond which points are dropped (default: the
                robot's reach plus a margin).
            point_margin: [m] each box reaches this far past the points it holds, for the
                surface between samples (about half the points' spacing or more).
            merge_tolerance: [m] how far a merged box may reach past the boxes of the
                cells it merged (``merge_point_boxes``).
            grid_yaw: [rad] the grid's turn about the planning frame's z; None: lined up
                with the walls of the first cloud taken and shifted to its planes
                (``grid_alignment``), and kept, so that every layer of this intake is in
                the same cells.
        """
        if not (math.isfinite(self_filter_padding) and self_filter_padding >= 0.0):
            raise InputError(f'self filter padding must be a finite number >= 0 [m], got '
                             f'{self_filter_padding}')
        for name, value in (('point margin', point_margin),
                            ('merge tolerance', merge_tolerance)):
            if not (math.isfinite(value) and value >= 0.0):
                raise InputError(f'{name} must be a finite number >= 0 [m], got {value}')
        self.robot = robot
        self.self_filter = SelfFilter(robot)
        self.padding = float(self_filter_padding)
        self.point_margin = float(point_margin)
        self.merge_tolerance = float(merge_tolerance)
        self.reach = float(robot.reach_radius() + _REACH_MARGIN if reach is None else reach)
        self.grid = VoxelGrid.about((0.0, 0.0, 0.0), self.reach, voxel_size)
        self._scratch = self.grid.bounds_scratch()
        if grid_yaw is not None and not math.isfinite(grid_yaw):
            raise InputError(f'grid yaw must be a finite angle [rad] or None, got {grid_yaw}')
        self.grid_yaw = None if grid_yaw is None else float(grid_yaw)

    def _align(self, x, y, z, T_planning_cloud: np.ndarray) -> None:
        """Turn and shift the grid to the cloud's walls and planes (``grid_alignment``)."""
        pose = grid_pose(x, y, z, T_planning_cloud, self.reach)
        grid = self.grid
        size = grid.voxel_size
        # Each plane mid-cell; one more cell keeps the reach covered after the shift.
        origin = np.asarray(grid.origin) + (pose.planes - np.asarray(grid.origin)
                                            - 0.5 * size) % size
        self.grid = VoxelGrid(tuple(origin.tolist()), size,
                              tuple(n + 1 for n in grid.shape))
        self._scratch = self.grid.bounds_scratch()
        self.grid_yaw = pose.yaw

    def _T_grid_planning(self) -> np.ndarray:
        """Return the planning frame in the grid's (4, 4): turned by -``grid_yaw``."""
        half = -0.5 * (self.grid_yaw or 0.0)
        return pose_matrix((0.0, 0.0, 0.0), (0.0, 0.0, math.sin(half), math.cos(half)))

    def occupied(self, points: np.ndarray) -> np.ndarray:
        """Return the sorted flat indices of the grid's cells holding points (N, 3) [m].

        The points are in the planning frame; the grid is turned by ``grid_yaw`` (0 before
        the first cloud, when the yaw is to be found from it).
        """
        points = np.asarray(points, dtype=float)
        return self.grid.occupied(points @ self._T_grid_planning()[:3, :3].T)

    def take(self, points, T_planning_cloud: np.ndarray, T_links: Optional[np.ndarray],
             previous: Optional[CloudLayer] = None) -> CloudLayer:
        """Return the layer of one cloud.

        Args:
            points: (N, 3) in the cloud's frame [m], or its (x, y, z) coordinates
                (``pointcloud.cloud_fields``: non-finite points are skipped).
            T_planning_cloud: (4, 4) the cloud's frame in the planning frame.
            T_links: (L, 4, 4) link poses at the cloud's time for the self filter (None:
                no self filter).
            previous: the layer before (None: none). A cell it held as an obstacle stays one
                when it comes within the padding of the arm, unless its points touch a link:
                the arm was brought next to that obstacle, it did not become the arm.
        """
        x, y, z = ((points[:, 0], points[:, 1], points[:, 2]) if isinstance(points, np.ndarray)
                   else points)
        if self.grid_yaw is None:
            self._align(x, y, z, T_planning_cloud)
        grid, T_grid_planning = self.grid, self._T_grid_planning()
        # A tail slice left out is within the margin of its box, when a slice is.
        flat, low, high = grid.occupied_bounds(
            x, y, z, T_grid_planning @ T_planning_cloud, self._scratch,
            trim=self.point_margin >= grid.voxel_size / SLICES)
        centres = grid.centres(flat)
        keep = np.einsum('ij,ij->i', centres, centres) <= (self.reach + grid.half_diagonal) ** 2
        removed = 0
        if T_links is not None:
            T_links = np.matmul(T_grid_planning, T_links)  # the grid's frame
            box_centres, box_half = 0.5 * (low + high), 0.5 * (high - low)
            on_robot = self.self_filter.on_robot(T_links, box_centres, self.padding, box_half)
            if previous is not None and previous.grid is grid and np.any(on_robot):
                # Without this, a cloud taken as the arm stands next to an obstacle would
                # open a hole in it where the next plan, starting there, could pass.
                near = np.flatnonzero(on_robot)
                held = near[np.isin(flat[near], previous.cells, assume_unique=True)]
                touching = self.self_filter.on_robot(T_links, box_centres[held], 0.0,
                                                     box_half[held])
                on_robot[held[~touching]] = False
            removed = int(np.count_nonzero(on_robot & keep))
            keep &= ~on_robot
        flat = flat[keep]
        box_centres, box_half = merge_point_boxes(grid, flat, low[keep], high[keep],
                                                  self.merge_tolerance, self.point_margin)
        rotation = np.ascontiguousarray(T_grid_planning[:3, :3].T)
        return CloudLayer(grid, flat, box_centres @ rotation.T, box_half, len(x), removed,
                          rotation)


def merge_cells(grid: VoxelGrid, flat: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Return axis-aligned boxes (centres (B, 3), half extents (B, 3)) holding exactly ``flat``.

    Args:
        grid: the grid.
        flat: sorted unique flat cell indices.
    """
    if not len(flat):
        return np.zeros((0, 3)), np.zeros((0, 3))
    ijk = grid.unravel(flat)
    # Runs along z: consecutive flat indices in one (x, y) column.
    starts = np.r_[True, (np.diff(flat) != 1) | (ijk[1:, 2] == 0)]
    ends = np.r_[starts[1:], True]
    x, y, z0, z1 = ijk[starts, 0], ijk[starts, 1], ijk[starts, 2], ijk[ends, 2]
    # Equal runs at consecutive y become slabs, then equal slabs at consecutive x boxes.
    (x, z0, z1), y0, y1 = _merge_intervals(np.stack([x, z0, z1], axis=1), y, y)
    (y0, y1, z0, z1), x0, x1 = _merge_intervals(np.stack([y0, y1, z0, z1], axis=1), x, x)
    low = np.stack([x0, y0, z0], axis=1).astype(float)
    high = np.stack([x1, y1, z1], axis=1).astype(float) + 1.0
    size = grid.voxel_size
    return (np.asarray(grid.origin) + 0.5 * (low + high) * size, 0.5 * (high - low) * size)


def merge_point_boxes(grid: VoxelGrid, flat: np.ndarray, low: np.ndarray, high: np.ndarray,
                      tolerance: float, margin: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """Return axis-aligned boxes (centres (B, 3), half extents (B, 3)) over cells' points.

    Each cell's points are a box (``VoxelGrid.occupied_bounds``). Boxes of neighbouring cells
    merge along z, then y, then x, into the box holding them, while that box reaches at most
    ``tolerance`` past the intersection of the merged boxes' extents across the axis of the
    merge and the gaps along it are at most ``tolerance``: a sensed surface stays a slab as
    thin as its points, and a slab crossing cell layers is still one box. Every box is then
    grown by ``margin`` on every side.

    Args:
        grid: the grid.
        flat: sorted unique flat cell indices.
        low: (K, 3) the lower corners of each cell's points' box [m].
        high: (K, 3) their upper corners [m].
        tolerance: [m] how far a merged box may reach past the boxes it merged.
        margin: [m] added on every side of every box.

    Returns:
        The boxes' centres and half extents; every point of a cell is in its box.
    """
    if not len(flat):
        return np.zeros((0, 3)), np.zeros((0, 3))
    ijk = grid.unravel(flat)
    _, ny, _ = grid.shape
    low, high = np.ascontiguousarray(low, float), np.ascontiguousarray(high, float)
    group = np.empty(len(flat), dtype=np.int64)
    # Along z within each (x, y) column: the cells are in that order already.
    low, high, inner_low, inner_high, first = merge_along(
        ijk[:, 0] * ny + ijk[:, 1], ijk[:, 2], low, high, low, high, 2, tolerance, group)
    ijk = ijk[first]
    # Then along y within each x slice, then along x. A group is numbered by its first row,
    # so the groups of one pass are already in the order the next one takes them in.
    for axis in (1, 0):
        line = ijk[:, 0] if axis == 1 else np.zeros(len(ijk), dtype=np.int64)
        group = np.empty(len(ijk), dtype=np.int64)
        low, high, inner_low, inner_high, first = merge_along(
            np.ascontiguousarray(line), np.ascontiguousarray(ijk[:, axis]), low, high,
            inner_low, inner_high, axis, tolerance, group)
        ijk = ijk[first]
    return 0.5 * (low + high), 0.5 * (high - low) + margin


def _merge_intervals(keys: np.ndarray, low: np.ndarray, high: np.ndarray):
    """Merge integer intervals [low, high] of rows with equal ``keys`` (R, m) that abut.

    Returns:
        The merged rows' keys as m arrays, their lows and their highs.
    """
    order = np.lexsort((low,) + tuple(keys[:, k] for k in range(keys.shape[1] - 1, -1, -1)))
    keys, low, high = keys[order], low[order], high[order]
    starts = np.r_[True, (keys[1:] != keys[:-1]).any(axis=1) | (low[1:] != high[:-1] + 1)]
    ends = np.r_[starts[1:], True]
    return tuple(keys[starts].T), low[starts], high[ends]


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T
