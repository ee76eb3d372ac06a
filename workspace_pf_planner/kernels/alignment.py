# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The compiled score of a grid's yaw: how sharply a cloud's points stack along its axes.

A vertical wall parallel to a horizontal axis puts its points in few bins of the coordinate
across it; turned away, they spread over many. The sum of the squared bin counts of both
horizontal coordinates is largest where the walls line up with the axes.
"""

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def sampled_points(x, y, z, R, t, reach, stride):
    """Return every ``stride``-th point within ``reach`` [m] of the origin: (M, 3) [m].

    Args:
        x: (N,) x coordinates in the cloud's frame (any strides; non-finite ones skipped).
        y: (N,) y coordinates.
        z: (N,) z coordinates.
        R: (3, 3) rotation of the cloud's frame in the planning frame.
        t: (3,) its translation [m].
        reach: [m] points farther from the planning frame's origin are left out.
        stride: every stride-th point is taken.
    """
    count = 0
    points = np.empty((x.shape[0] // stride + 1, 3))
    for i in range(0, x.shape[0], stride):
        cx, cy, cz = float(x[i]), float(y[i]), float(z[i])
        wx = R[0, 0] * cx + R[0, 1] * cy + R[0, 2] * cz + t[0]
        wy = R[1, 0] * cx + R[1, 1] * cy + R[1, 2] * cz + t[1]
        wz = R[2, 0] * cx + R[2, 1] * cy + R[2, 2] * cz + t[2]
        # Written so that NaNs fail the comparison and are skipped.
        if not (wx * wx + wy * wy + wz * wz <= reach * reach):
            continue
        points[count, 0], points[count, 1], points[count, 2] = wx, wy, wz
        count += 1
    return points[:count]


@numba.njit(cache=True, nogil=True)
def yaw_scores(points, yaws, bin_size, reach):
    """Return each yaw's score over ``sampled_points`` (M, 3) within ``reach`` [m].

    ``yaws`` (Y,) [rad]: candidate turns of the grid about z; ``bin_size`` [m]: the bins'
    width along each of the grid's horizontal axes.
    """
    bins = int(2.0 * reach / bin_size) + 2
    across = np.zeros(bins, dtype=np.int64)
    along = np.zeros(bins, dtype=np.int64)
    scores = np.zeros(yaws.shape[0])
    for k in range(yaws.shape[0]):
        c, s = math.cos(yaws[k]), math.sin(yaws[k])
        across[:] = 0
        along[:] = 0
        for i in range(points.shape[0]):
            px, py = points[i, 0], points[i, 1]
            across[int((c * px + s * py + reach) / bin_size)] += 1
            along[int((c * py - s * px + reach) / bin_size)] += 1
        score = 0.0
        for b in range(bins):
            score += float(across[b]) * across[b] + float(along[b]) * along[b]
        scores[k] = score
    return scores


@numba.njit(cache=True, nogil=True)
def axis_peaks(points, yaw, bin_size, reach):
    """Return where the most points stack along each axis of a grid turned by ``yaw`` [m].

    The centre of the fullest ``bin_size`` bin of each coordinate of ``sampled_points``
    (M, 3) within ``reach`` (the grid's x, y and the planning frame's z): the planes of the
    largest wall across each horizontal axis and of the largest level surface. Zeros when
    there are no points.
    """
    bins = int(2.0 * reach / bin_size) + 2
    counts = np.zeros((3, bins), dtype=np.int64)
    c, s = math.cos(yaw), math.sin(yaw)
    for i in range(points.shape[0]):
        px, py = points[i, 0], points[i, 1]
        counts[0, int((c * px + s * py + reach) / bin_size)] += 1
        counts[1, int((c * py - s * px + reach) / bin_size)] += 1
        counts[2, int((points[i, 2] + reach) / bin_size)] += 1
    peaks = np.zeros(3)
    for a in range(3):
        best = 0
        for b in range(bins):
            if counts[a, b] > counts[a, best]:
                best = b
        if counts[a, best] > 0:
            peaks[a] = (best + 0.5) * bin_size - reach
    return peaks
