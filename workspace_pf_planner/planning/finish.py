# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Finishing a found path: shortcut it, verify it exactly, repair it by detours or a re-plan."""

import time
from typing import Callable, Optional, Tuple

import numpy as np

from .escapes.tree import bidirectional_tree
from .result import Status
from .search import Search
from .timing import segment_duration

# Random shortcutting stops after this many failed attempts in a row: by then the path is
# close to what more attempts would give, and each costs a motion check.
SHORTCUT_PATIENCE = 10
# Share of the time limit the shortcuts of a re-planned path may take, even past the budget.
REPLAN_SHORTCUT_SHARE = 0.05


def finish_path(search: Search, path: np.ndarray) -> Tuple[np.ndarray, Status]:
    """Shortcut a found path, then verify it rigorously; return (path, reason).

    Shortcuts are searched with the fast hull checks for at most 15 % of the time limit,
    even past the budget (a jagged descent path would give a slow stop-and-go
    trajectory). The result is verified at ``collision_resolution`` on the exact meshes
    and repaired by detours where a segment fails; failing that, the unshortened path is
    verified instead and repaired where needed.
    """
    params, stats = search.params, search.stats
    raw = drop_duplicates(path)
    stats['descent_points'] = len(raw)
    short = _shortcut(search, raw, 0.15 * params.time_limit)
    # A failed verification gets its own time for detours: 10 % of the limit for the
    # shortcut path, 5 % more for the unshortened one.
    short, ok = verify_and_repair(search, short, 0.1 * params.time_limit, replan=False)
    if ok:
        return short, Status.REACHED
    stats['shortcuts_rejected'] = stats.get('shortcuts_rejected', 0) + 1
    repaired, ok = verify_and_repair(search, raw, 0.05 * params.time_limit)
    if ok:
        return repaired, Status.REACHED
    return raw, Status.TIMEOUT if search.budget.spent() else Status.LOCAL_MINIMUM


def verify_and_repair(search: Search, path: np.ndarray, detour_time: float,
                      replan: bool = True) -> Tuple[np.ndarray, bool]:
    """Verify the path exactly, repairing the segments that fail; return (path, valid).

    A search segment can graze an obstacle between its coarse checks (a tree edge passing a
    fraction of a millimetre from a shelf). A failing segment is
    first bypassed by a detour waypoint (``detour``, for ``detour_time`` seconds from
    the first failure, even past the budget); when none is found and ``replan``, the
    tree re-plans from a few waypoints before it, within the budget.
    """
    motion, budget, stats = search.motion, search.budget, search.stats
    path = drop_duplicates(path)
    first = 0
    detour_deadline = None
    for _ in range(10):
        valid, bad = motion.path_valid(path, first)
        if valid:
            return path, True
        stats['repairs'] += 1
        if detour_deadline is None:
            detour_deadline = time.perf_counter() + detour_time
        detour = detour_waypoint(search, path[bad], path[bad + 1], detour_deadline)
        if detour is not None:
            path = np.insert(path, bad + 1, detour, axis=0)
            first = bad  # the segments before were verified
            continue
        if budget.spent() or not replan:
            return path, False
        # Back off to a configuration a few steps before the bad segment, re-plan to goal.
        keep = max(0, bad - 3)
        prefix = list(path[:keep + 1])
        tail = bidirectional_tree(search, prefix)
        if tail is None:
            return path, False
        # The tree's path turns at every node: shortcut it as a found path is (each corner
        # would be a blend for the timing to verify, and a slower motion).
        path = _shortcut(search, drop_duplicates(np.array(tail)),
                         REPLAN_SHORTCUT_SHARE * search.params.time_limit)
        first = 0
    return path, False


def _shortcut(search: Search, path: np.ndarray, seconds: float) -> np.ndarray:
    """Return ``shortcut_path`` of a search's path, within ``seconds`` even past the budget.

    With the search's hull checks at a coarse resolution; the rigorous check follows.
    """
    params = search.params
    velocity = search.model.velocity_limits * params.velocity_scaling
    return shortcut_path(
        path, search.motion.shortcut_motion_valid, params.shortcut_iterations, search.rng,
        time.perf_counter() + seconds,
        lambda a, b: segment_duration(a, b, velocity, params.acceleration_limit))


def detour_waypoint(search: Search, q_a: np.ndarray, q_b: np.ndarray, deadline: float
                    ) -> Optional[np.ndarray]:
    """Return a waypoint m such that q_a → m → q_b verifies, or None.

    Candidates are the segment's middle displaced at random (seeded), by a radius that
    grows from 0.02 rad to half the segment's length; each is screened by the search's
    checks (with the shortcut clearance) before the rigorous ones.
    """
    params, model, motion = search.params, search.model, search.motion
    resolution = params.collision_resolution
    middle = 0.5 * (q_a + q_b)
    length = float(np.linalg.norm(q_b - q_a))
    tries = 20
    for attempt in range(tries):
        if time.perf_counter() > deadline:
            return None
        radius = 0.02 + 0.5 * length * attempt / tries
        direction = search.rng.standard_normal(model.dof)
        candidate = np.clip(middle + radius * direction / np.linalg.norm(direction),
                            model.lower_limits, model.upper_limits)
        if not all(motion.shortcut_motion_valid(a, b)
                   for a, b in ((q_a, candidate), (candidate, q_b))):
            continue
        if search.world.in_collision(candidate, exact=True):
            continue
        if all(motion.verified_motion_valid(a, b, resolution)
               for a, b in ((q_a, candidate), (candidate, q_b))):
            return candidate
    return None


def drop_duplicates(path: np.ndarray) -> np.ndarray:
    """Return the path without consecutive repeated configurations."""
    keep = [0] + [i for i in range(1, len(path)) if np.any(path[i] != path[i - 1])]
    return np.asarray(path)[keep]


def shortcut_path(path: np.ndarray, motion_valid: Callable[[np.ndarray, np.ndarray], bool],
                  attempts: int, rng: np.random.Generator,
                  deadline: Optional[float] = None,
                  segment_cost: Optional[Callable[[np.ndarray, np.ndarray], float]] = None
                  ) -> np.ndarray:
    """Return a path shortened by straight moves that ``motion_valid`` accepts.

    First a greedy pass joins each kept waypoint to the last one when it can, else to a
    far later one it can reach (found by bisection); then up to
    ``attempts`` random shortcuts between points on two different segments that lower the
    path's cost, stopping after ``SHORTCUT_PATIENCE`` failures in a row. The cost is the sum of
    ``segment_cost`` over the segments (default: joint-space length); with rest-to-rest
    timing, pass ``segment_duration`` so that a shortcut that adds stops without saving
    time is not taken.

    Args:
        path: (N, n) waypoints whose consecutive segments are valid.
        motion_valid: checks the straight motion between two configurations.
        attempts: random shortcut attempts after the greedy pass.
        rng: random generator (seeded by the caller).
        deadline: ``time.perf_counter()`` value after which no more shortcuts are tried;
            the waypoints not yet reached are then kept as they are.
        segment_cost: cost of the straight segment between two configurations.

    Returns:
        (K, n) waypoints, K <= N, with the same first and last configuration.
    """
    path = np.asarray(path, float)
    if len(path) <= 2:
        return path.copy()
    cost = segment_cost or (lambda q_a, q_b: float(np.linalg.norm(q_b - q_a)))
    kept = [0]
    i, last = 0, len(path) - 1
    while i < last:
        if deadline is not None and time.perf_counter() > deadline:
            kept.extend(range(i + 1, last + 1))
            break
        # The end first: one check, where a descent path's open last stretch would
        # otherwise take a bisection of checks.
        if last - i > 1 and motion_valid(path[i], path[last]):
            kept.append(last)
            break
        # Bisection between the next waypoint (reachable: the path's own segment) and the
        # end: a descent path is seen far from each waypoint, so this beats doubling from
        # the next one, whose short checks all succeed.
        good, bad = i + 1, last
        while bad - good > 1:
            middle = (good + bad) // 2
            if motion_valid(path[i], path[middle]):
                good = middle
            else:
                bad = middle
        kept.append(good)
        i = good
    waypoints = [path[k] for k in kept]
    failures = 0
    for _ in range(attempts):
        if len(waypoints) <= 2 or failures >= SHORTCUT_PATIENCE or (
                deadline is not None and time.perf_counter() > deadline):
            break
        a, b = sorted(rng.choice(len(waypoints) - 1, size=2, replace=False))
        if b == a:
            continue
        s, t = rng.uniform(), rng.uniform()
        q_a = waypoints[a] + s * (waypoints[a + 1] - waypoints[a])
        q_b = waypoints[b] + t * (waypoints[b + 1] - waypoints[b])
        replaced = sum(cost(waypoints[k], waypoints[k + 1]) for k in range(a, b + 1))
        if cost(waypoints[a], q_a) + cost(q_a, q_b) + cost(q_b, waypoints[b + 1]) >= replaced:
            failures += 1
            continue
        if motion_valid(q_a, q_b):
            waypoints = waypoints[:a + 1] + [q_a, q_b] + waypoints[b + 1:]
            failures = 0
        else:
            failures += 1
    cleaned = [waypoints[0]]
    for q in waypoints[1:]:
        if np.linalg.norm(q - cleaned[-1]) > 1e-12:
            cleaned.append(q)
    return np.array(cleaned)
