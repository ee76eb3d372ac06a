# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""From a descent path to a timed trajectory: shortcut, then time within the limits.

Timing keeps the trajectory on the verified path: every segment between two waypoints is a
straight joint-space move, timed by one trapezoidal velocity profile shared by all joints (the
joint with the tightest limit sets the pace) that starts and ends at rest. Sampled points lie
on the checked segments, so the trajectory is as collision-free as the path.
"""

from dataclasses import dataclass
import math
import time
from typing import Callable, Optional

import numpy as np

# Random shortcutting stops after this many failed attempts in a row: by then the path is
# close to what more attempts would give, and each costs a motion check.
_SHORTCUT_PATIENCE = 10


@dataclass(frozen=True)
class Trajectory:
    """Timed joint trajectory: positions and velocities at strictly increasing times."""

    times: np.ndarray  # (M,) [s] from the start, strictly increasing, times[0] = 0
    positions: np.ndarray  # (M, n)
    velocities: np.ndarray  # (M, n)

    @property
    def duration(self) -> float:
        """Time of the last point [s]."""
        return float(self.times[-1]) if len(self.times) else 0.0


def shortcut_path(path: np.ndarray, motion_valid: Callable[[np.ndarray, np.ndarray], bool],
                  attempts: int, rng: np.random.Generator,
                  deadline: Optional[float] = None,
                  segment_cost: Optional[Callable[[np.ndarray, np.ndarray], float]] = None
                  ) -> np.ndarray:
    """Shorten a path by straight moves that ``motion_valid`` accepts.

    First a greedy pass joins each kept waypoint to the last one when it can, else to a
    far later one it can reach (found by bisection); then up to
    ``attempts`` random shortcuts between points on two different segments that lower the
    path's cost, stopping after ten failures in a row. The cost is the sum of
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
        # otherwise take a bisection of checks (demo plans 95 -> 90 ms).
        if last - i > 1 and motion_valid(path[i], path[last]):
            kept.append(last)
            break
        # Bisection between the next waypoint (reachable: the path's own segment) and the
        # end. A descent path is seen far from each waypoint, so this beat doubling from
        # the next one, whose short checks all succeed: 22 captured paths, shortcuts
        # 10-15 % faster and 4 % shorter in duration.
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
        if len(waypoints) <= 2 or failures >= _SHORTCUT_PATIENCE or (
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


def _trapezoid(length: float, velocity: float, acceleration: float):
    """Duration and accel time of a rest-to-rest move of ``length`` along a path parameter."""
    t_accel = velocity / acceleration
    if acceleration * t_accel ** 2 >= length:  # Triangle: never reaches cruise velocity.
        t_accel = math.sqrt(length / acceleration)
        return 2.0 * t_accel, t_accel, acceleration * t_accel
    return length / velocity + t_accel, t_accel, velocity


def _segment_limits(delta: np.ndarray, velocity_limits: np.ndarray,
                    acceleration_limit: float):
    """Bounds of s-dot and s-ddot along q_a + s·delta, s in [0, 1], from the joint limits."""
    moving = np.abs(delta) > 1e-15
    if not np.any(moving):
        return None
    magnitude = np.abs(delta[moving])
    return (float(np.min(velocity_limits[moving] / magnitude)),
            float(acceleration_limit / magnitude.max()))


def segment_duration(q_a: np.ndarray, q_b: np.ndarray, velocity_limits: np.ndarray,
                     acceleration_limit: float) -> float:
    """Duration [s] of the rest-to-rest straight move q_a -> q_b that time_parameterize gives."""
    limits = _segment_limits(np.asarray(q_b, float) - np.asarray(q_a, float),
                             np.asarray(velocity_limits, float), acceleration_limit)
    return 0.0 if limits is None else _trapezoid(1.0, *limits)[0]


def time_parameterize(path: np.ndarray, velocity_limits: np.ndarray,
                      acceleration_limit: float, sample_time: float) -> Trajectory:
    """Time a piecewise-straight path within joint velocity and acceleration limits.

    Args:
        path: (N, n) waypoints.
        velocity_limits: per-joint velocity limits (n,) [rad/s or m/s], positive.
        acceleration_limit: one acceleration limit for every joint [rad/s² or m/s²].
        sample_time: spacing of the output points within a segment [s]; segment ends are
            always included.

    Returns:
        A Trajectory starting at path[0] at rest and ending at path[-1] at rest.
    """
    path = np.asarray(path, float)
    velocity_limits = np.asarray(velocity_limits, float)
    times, positions, velocities = [0.0], [path[0]], [np.zeros(path.shape[1])]
    t0 = 0.0
    for q_a, q_b in zip(path[:-1], path[1:]):
        delta = q_b - q_a
        limits = _segment_limits(delta, velocity_limits, acceleration_limit)
        if limits is None:
            continue
        # Along s in [0, 1]: joint k moves by delta_k * s, so its limits bound s-dot, s-ddot.
        s_velocity, s_acceleration = limits
        duration, t_accel, peak = _trapezoid(1.0, s_velocity, s_acceleration)
        count = max(1, int(math.ceil(duration / sample_time)))
        for k in range(1, count + 1):
            t = duration * k / count
            if t <= t_accel:
                s, s_dot = 0.5 * s_acceleration * t * t, s_acceleration * t
            elif t >= duration - t_accel:
                r = duration - t
                s, s_dot = 1.0 - 0.5 * s_acceleration * r * r, s_acceleration * r
            else:
                s = 0.5 * s_acceleration * t_accel ** 2 + peak * (t - t_accel)
                s_dot = peak
            times.append(t0 + t)
            positions.append(q_a + delta * min(max(s, 0.0), 1.0))
            velocities.append(delta * s_dot)
        velocities[-1] = np.zeros_like(delta)
        positions[-1] = q_b.copy()
        t0 += duration
    return Trajectory(np.array(times), np.array(positions), np.array(velocities))
