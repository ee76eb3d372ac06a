# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A point cloud as obstacles: voxel-filtered, robot removed, merged into boxes.

Each occupied cell is an obstacle the collision world and the compiled kernels already take
(a box the cell's size, or a sphere through its corners). Thousands of cells as thousands of
obstacles make every repulsion and broad-phase query as many columns wide, so the cells are
merged first: runs along z, then equal runs along y, then equal slabs along x, each a box
holding exactly its cells. A sensed wall or shelf board becomes a handful of boxes.
"""

from dataclasses import dataclass
import math
from typing import Optional, Tuple

import numpy as np

from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import Obstacle
from ..exceptions import InputError
from .self_filter import SelfFilter
from .voxel_filter import VoxelGrid

# Beyond the robot's reach, cells are kept this much farther [m] (they can still repel a link
# near its limit of reach).
_REACH_MARGIN = 0.1


@dataclass(frozen=True)
class CloudLayer:
    """The obstacles a cloud gives, in the planning frame."""

    grid: VoxelGrid
    cells: np.ndarray  # (K,) int64: the occupied cells kept, sorted flat indices
    box_centres: np.ndarray  # (B, 3) [m]: the merged boxes' centres (axis-aligned)
    box_half_extents: np.ndarray  # (B, 3) [m]: their half extents
    points_in: int  # points the cloud held (non-finite ones included)
    removed_on_robot: int  # occupied cells taken for the robot itself

    @property
    def cell_centres(self) -> np.ndarray:
        """Return the kept cells' centres (K, 3) [m]."""
        return self.grid.centres(self.cells)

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
        return tuple(Obstacle(f'{prefix}/{i}', 'box', _translation(c), size=tuple(2.0 * h))
                     for i, (c, h) in enumerate(zip(self.box_centres, self.box_half_extents)))


class CloudIntake:
    """Turn clouds into ``CloudLayer``s for one robot: the grid is built once."""

    def __init__(self, robot: RobotGeometry, voxel_size: float = 0.02,
                 self_filter_padding: float = 0.02, reach: Optional[float] = None):
        """Size the grid to the robot's reach.

        Args:
            robot: the robot's geometry (its root link is the planning frame's origin).
            voxel_size: the cells' edge [m].
            self_filter_padding: cells within this [m] of a link are taken for the robot.
            reach: radius [m] about the root beyond which points are dropped (default: the
                robot's reach plus a margin).
        """
        if not (math.isfinite(self_filter_padding) and self_filter_padding >= 0.0):
            raise InputError(f'self filter padding must be a finite number >= 0 [m], got '
                             f'{self_filter_padding}')
        self.robot = robot
        self.self_filter = SelfFilter(robot)
        self.padding = float(self_filter_padding)
        self.reach = float(robot.reach_radius() + _REACH_MARGIN if reach is None else reach)
        self.grid = VoxelGrid.about((0.0, 0.0, 0.0), self.reach, voxel_size)
        self._occupancy = self.grid.scratch()

    def take(self, points, T_planning_cloud: np.ndarray,
             T_links: Optional[np.ndarray]) -> CloudLayer:
        """Return the layer of one cloud.

        Args:
            points: (N, 3) in the cloud's frame [m], or its (x, y, z) coordinates
                (``pointcloud.cloud_fields``: non-finite points are skipped).
            T_planning_cloud: (4, 4) the cloud's frame in the planning frame.
            T_links: (L, 4, 4) link poses at the cloud's time for the self filter (None:
                no self filter).
        """
        x, y, z = ((points[:, 0], points[:, 1], points[:, 2]) if isinstance(points, np.ndarray)
                   else points)
        grid = self.grid
        flat = grid.occupied_fields(x, y, z, T_planning_cloud, self._occupancy)
        centres = grid.centres(flat)
        keep = np.einsum('ij,ij->i', centres, centres) <= (self.reach + grid.half_diagonal) ** 2
        removed = 0
        if T_links is not None:
            on_robot = self.self_filter.on_robot(T_links, centres,
                                                 self.padding + grid.half_diagonal)
            removed = int(np.count_nonzero(on_robot & keep))
            keep &= ~on_robot
        flat = flat[keep]
        box_centres, box_half = merge_cells(grid, flat)
        return CloudLayer(grid, flat, box_centres, box_half, len(x), removed)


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
