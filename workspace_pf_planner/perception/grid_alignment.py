# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The voxel grid lined up with a cloud's walls: its yaw, and its cells about the planes.

A wall, a shelf's side or a box's face turned away from the grid's axes crosses the cells as
a staircase: neighbouring cells' boxes sit a few millimetres apart across the wall, and no
merge that keeps its boxes close to their points can join them, so the surface stays a box
per cell or two. Lined up with the grid, the same surface merges into a few slabs
(``cloud_layer.merge_point_boxes``). Indoor scenes are mostly built square; the yaw that
stacks the points most sharply along the grid's horizontal axes is taken, coarse to fine.
A plane lying on a cell face splits its noisy points between two layers of cells whose
boxes merge badly: the grid is also shifted to put the largest plane across each axis
mid-cell.
"""

import math
from typing import NamedTuple

import numpy as np

from ..kernels.alignment import axis_peaks, sampled_points, yaw_scores

# The points scored (every k-th of the cloud), the bins' width of the yaw's score and of
# the planes' offsets [m], and the yaw's search: every 5 degrees over a quarter turn, then
# 1 and 0.25 degrees about the best.
SAMPLE = 20_000
BIN_SIZE = 0.01
PLANE_BIN = 0.002
_STEPS = ((math.radians(5.0), 18), (math.radians(1.0), 4), (math.radians(0.25), 3))


class GridPose(NamedTuple):
    """How the voxel grid is placed in the planning frame."""

    yaw: float  # [rad] in [0, pi/2): the turn about the planning frame's z
    planes: np.ndarray  # (3,) [m]: the largest planes' offsets along the turned axes


def grid_pose(x, y, z, T_planning_cloud: np.ndarray, reach: float) -> GridPose:
    """Return the yaw that lines the grid up with the cloud's walls, and their planes.

    Args:
        x: (N,) x coordinates in the cloud's frame (``pointcloud.cloud_fields``).
        y: (N,) y coordinates.
        z: (N,) z coordinates.
        T_planning_cloud: (4, 4) the cloud's frame in the planning frame.
        reach: [m] only points within this of the planning frame's origin count.

    Returns:
        Yaw 0 and planes at 0 when no point is within reach.
    """
    T = np.asarray(T_planning_cloud, dtype=float)
    points = sampled_points(x, y, z, np.ascontiguousarray(T[:3, :3]),
                            np.ascontiguousarray(T[:3, 3]), float(reach),
                            max(1, len(x) // SAMPLE))
    if not len(points):
        return GridPose(0.0, np.zeros(3))
    best = 0.0
    for k, (step, count) in enumerate(_STEPS):
        yaws = (np.arange(count, dtype=float) * step if k == 0
                else best + np.arange(-count, count + 1, dtype=float) * step)
        best = float(yaws[int(np.argmax(yaw_scores(points, yaws, BIN_SIZE, float(reach))))])
    yaw = best % (0.5 * math.pi)
    return GridPose(yaw, axis_peaks(points, yaw, PLANE_BIN, float(reach)))
