# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Voxel filtering of points on a dense occupancy grid about the robot.

A grid of four bytes per cell over the robot's reach is small (a 3 m cube at 2 cm is 14 MB)
and turns the voxel hash into one compiled pass (``kernels.voxels``) that lists each cell
the first time and counts its points per slice: no hashing of keys, no sort of the points.
Points outside the grid are out of the robot's reach and are dropped.
"""

from dataclasses import dataclass
import math
from typing import List, Optional, Tuple

import numpy as np

from ..exceptions import InputError
from ..kernels.voxels import occupy_cells_bounded, SLICES

# A grid larger than this many cells is refused (a voxel size far too small for the reach).
MAX_CELLS = 64_000_000


@dataclass(frozen=True)
class VoxelGrid:
    """Axis-aligned cells of one size over a box of the planning frame."""

    origin: Tuple[float, float, float]  # [m]: the lower corner of cell (0, 0, 0)
    voxel_size: float  # [m]: the cells' edge
    shape: Tuple[int, int, int]  # cells along x, y, z

    def __post_init__(self):
        """Reject grids that are empty, not finite or too large to hold."""
        if not (math.isfinite(self.voxel_size) and self.voxel_size > 0.0):
            raise InputError(f'voxel size must be a positive finite number [m], got '
                             f'{self.voxel_size}')
        if len(self.shape) != 3 or min(self.shape) < 1:
            raise InputError(f'voxel grid shape must be 3 positive counts, got {self.shape}')
        if int(np.prod(self.shape, dtype=np.int64)) > MAX_CELLS:
            raise InputError(f'voxel grid of {self.shape} cells is larger than {MAX_CELLS}; '
                             f'use a larger voxel size')

    @classmethod
    def about(cls, centre, half_extent: float, voxel_size: float) -> 'VoxelGrid':
        """Return the grid of ``voxel_size`` cells covering a cube of ``half_extent`` [m]."""
        if not (math.isfinite(voxel_size) and voxel_size > 0.0):
            raise InputError(f'voxel size must be a positive finite number [m], got '
                             f'{voxel_size}')
        cells = max(1, int(math.ceil(2.0 * half_extent / voxel_size)))
        origin = tuple(float(c) - 0.5 * cells * voxel_size for c in centre)
        return cls(origin, float(voxel_size), (cells, cells, cells))

    @property
    def cell_count(self) -> int:
        """Return the number of cells."""
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def half_diagonal(self) -> float:
        """Return the distance [m] from a cell's centre to its corners."""
        return 0.5 * math.sqrt(3.0) * self.voxel_size

    def occupied(self, points: np.ndarray) -> np.ndarray:
        """Return the sorted, unique flat indices of the cells holding points (N, 3) [m]."""
        points = np.asarray(points)
        return self.occupied_bounds(points[:, 0], points[:, 1], points[:, 2], np.eye(4))[0]

    def occupied_bounds(self, x: np.ndarray, y: np.ndarray, z: np.ndarray,
                        T_grid_points: np.ndarray, scratch: Optional[List[np.ndarray]] = None,
                        trim: bool = False) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the occupied cells and a box about the points each holds.

        Args:
            x: (N,) x coordinates (``pointcloud.cloud_fields``); non-finite points and
                points outside the grid are skipped.
            y: (N,) y coordinates.
            z: (N,) z coordinates.
            T_grid_points: (4, 4) the points' frame in the grid's (the planning frame).
            scratch: ``bounds_scratch()``'s arrays, reused across clouds.
            trim: leave out an end slice of one or two points beside a slice of three or
                more (a noise tail); its points are then within a slice of the box.

        Returns:
            The sorted flat indices (K,) of the cells holding points, and per cell the lower
            (K, 3) and upper (K, 3) corners [m] of a box holding its points: the cell's
            slices (a tenth of a cell along each axis) that hold points, first to last
            (with ``trim``, but for the tails).
        """
        slots, found, words, first, last = (self.bounds_scratch() if scratch is None
                                            else scratch)
        needed = min(len(x), self.cell_count)
        if len(found) < needed:
            found, words = np.empty(needed, dtype=np.int64), np.empty(needed, dtype=np.uint64)
            first, last = np.empty((needed, 3), np.uint8), np.empty((needed, 3), np.uint8)
            if scratch is not None:
                scratch[1:] = [found, words, first, last]
        T = np.asarray(T_grid_points, dtype=float)
        count = occupy_cells_bounded(
            x, y, z, np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]),
            np.asarray(self.origin, float), 1.0 / self.voxel_size,
            np.asarray(self.shape, np.int64), slots, found, words, first, last, bool(trim))
        order = np.argsort(found[:count])
        flat = found[order]
        corner = self.unravel(flat) * float(SLICES)
        low = (corner + first[order]) * (self.voxel_size / SLICES) + self.origin
        high = (corner + last[order] + 1.0) * (self.voxel_size / SLICES) + self.origin
        return flat, low, high

    def bounds_scratch(self) -> List[np.ndarray]:
        """Return ``occupied_bounds``' scratch: the cells' slots, cells, counts, slices."""
        return [np.zeros(self.cell_count, dtype=np.uint32), np.empty(0, dtype=np.int64),
                np.empty(0, dtype=np.uint64), np.empty((0, 3), np.uint8),
                np.empty((0, 3), np.uint8)]

    def centres(self, flat: np.ndarray) -> np.ndarray:
        """Return the centres of cells given by flat index: (K, 3) [m]."""
        return (self.unravel(flat) + 0.5) * self.voxel_size + np.asarray(self.origin)

    def unravel(self, flat: np.ndarray) -> np.ndarray:
        """Return the (K, 3) int64 cell coordinates of flat indices."""
        _, ny, nz = self.shape
        flat = np.asarray(flat, dtype=np.int64)
        return np.stack([flat // (ny * nz), (flat // nz) % ny, flat % nz], axis=1)


def voxel_downsample(points: np.ndarray, grid: VoxelGrid) -> np.ndarray:
    """Return the centres (K, 3) of the grid's cells holding points: one point per voxel."""
    return grid.centres(grid.occupied(points))
