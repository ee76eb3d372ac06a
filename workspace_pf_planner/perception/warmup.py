# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Loading the compiled cloud kernels (``kernels.voxels``) before the first cloud needs them."""

import numpy as np

from ..kernels.alignment import axis_peaks, sampled_points, yaw_scores
from ..kernels.voxels import cells_on_robot, occupy_cells_bounded


def load_cloud_kernels() -> None:
    """Run the voxel pass, the grid alignment's and the self filter's kernels once.

    A process's first call of each loads it from numba's cache (or compiles it, once per
    install); the types are those the node passes (float32 and float64 strided coordinates).
    """
    found = np.empty(8, dtype=np.int64)
    slots, words = np.zeros(8, dtype=np.uint32), np.empty(8, dtype=np.uint64)
    first, last = np.empty((8, 3), dtype=np.uint8), np.empty((8, 3), dtype=np.uint8)
    R, t, origin = np.eye(3), np.zeros(3), np.zeros(3)
    shape = np.array([2, 2, 2], dtype=np.int64)
    for dtype in (np.float32, np.float64):
        records = np.full((4, 4), 0.5, dtype=dtype)  # strided views, as of a cloud's bytes
        for x in (records[:, 0], np.ascontiguousarray(records[:, 0])):
            occupy_cells_bounded(x, x, x, R, t, origin, 1.0, shape, slots, found, words,
                                 first, last, True)
            sampled_points(x, x, x, R, t, 1.0, 1)
    points = np.zeros((2, 3))
    yaw_scores(points, np.zeros(1), 0.5, 1.0)
    axis_peaks(points, 0.0, 0.5, 1.0)
    centres = np.zeros((2, 3))
    one = np.zeros(1, dtype=np.int64)
    cells_on_robot(centres, np.zeros((2, 3)), np.zeros((1, 3)), np.ones(1), np.zeros((1, 3)),
                   np.ones(1), np.zeros(1), one, one + 1, np.zeros((1, 4)), one, one, 0.01,
                   np.zeros(2, dtype=bool))
