# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Homogeneous transforms from positions and x, y, z, w quaternions."""

import math
from typing import Sequence

import numpy as np

from ..exceptions import InputError


def quaternion_to_matrix(xyzw: Sequence[float]) -> np.ndarray:
    """Return the rotation matrix (3, 3) of a quaternion x, y, z, w; its norm must be > 0."""
    x, y, z, w = (float(c) for c in xyzw)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not norm > 1e-9 or not math.isfinite(norm):
        raise InputError(f'orientation {list(xyzw)} is not a usable quaternion (norm {norm})')
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def pose_matrix(position: Sequence[float], orientation_xyzw: Sequence[float] = (0, 0, 0, 1)
                ) -> np.ndarray:
    """Return the homogeneous transform (4, 4) of a position and an x, y, z, w quaternion."""
    position = np.asarray(position, dtype=float).reshape(-1)
    if position.shape != (3,) or not np.all(np.isfinite(position)):
        raise InputError(f'position {position.tolist()} must be three finite numbers')
    T = np.eye(4)
    T[:3, :3] = quaternion_to_matrix(orientation_xyzw)
    T[:3, 3] = position
    return T
