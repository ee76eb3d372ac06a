# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Random walks out of a stall (Barraquand and Latombe's escape from local minima)."""

from typing import List, Optional

import numpy as np

from ..motion_check import MotionChecker


def random_walk(motion: MotionChecker, q0: np.ndarray, amplitude: np.ndarray, steps: int,
                rng: np.random.Generator) -> Optional[List[np.ndarray]]:
    """Return a collision-free random walk of ``steps`` moves, or None when none was free.

    Each move is at most ±3·``amplitude``/``steps`` per joint, clipped to the joint limits and
    checked by the search's motion check; blocked moves are skipped.
    """
    lower, upper = motion.model.lower_limits, motion.model.upper_limits
    coarse = motion.search_resolution
    walk = [q0]
    q = q0
    for _ in range(steps):
        candidate = np.clip(q + rng.uniform(-1, 1, q.shape) * amplitude / steps * 3,
                            lower, upper)
        if motion.search_motion_valid(q, candidate, coarse):
            q = candidate
            walk.append(q)
    return walk if len(walk) > 1 else None
