# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Escapes from a stalled descent: random walks, then a bidirectional tree of descents.

The tree's roots also grow by tool moves out of narrow goals: a straight retreat
(``retreat``) and, where that is blocked, a lift (``lift``), both along ``tool_line``.
"""

from typing import List, Tuple

import numpy as np

from ..result import Status
from ..search import Search
from .random_walk import random_walk
from .tree import bidirectional_tree

# Random walks before the tree.
RANDOM_WALKS = 1


def escape(search: Search, path: List[np.ndarray]) -> Tuple[List[np.ndarray], Status]:
    """Return (path, reason) after random walks from the stall, then the tree."""
    budget, stats = search.budget, search.stats
    goal = search.goal
    low, high = search.model.sampling_bounds()
    span = high - low
    best_path = list(path)
    best_error = float(np.linalg.norm(best_path[-1] - goal))
    # Walks sized to the problem: a tenth of each joint's range.
    for walk in range(RANDOM_WALKS):
        if budget.spent():
            break
        stats['random_walks'] += 1
        walked = random_walk(search.motion, best_path[-1], 0.1 * span * (walk + 1), 15,
                             search.rng)
        if walked is None:
            continue
        descent, reason = search.descend(search.field, walked[-1], goal, max_iterations=100)
        candidate = best_path + walked[1:] + descent[1:]
        if reason == Status.REACHED:
            return candidate, Status.REACHED
        error = float(np.linalg.norm(candidate[-1] - goal))
        if error < best_error:
            best_path, best_error = candidate, error
    if budget.spent():
        return best_path, Status.TIMEOUT
    tree_path = bidirectional_tree(search, best_path)
    if tree_path is not None:
        return tree_path, Status.REACHED
    if budget.preempted():
        return best_path, Status.PREEMPTED
    return best_path, (Status.LOCAL_MINIMUM if budget.iterations < budget.max_iterations
                       else Status.MAX_ITERATIONS)
