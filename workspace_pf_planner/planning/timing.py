# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Rest-to-rest timing of a piecewise-straight path within the joint limits.

Timing keeps the trajectory on the verified path: every segment between two waypoints is a
straight joint-space move, timed by one trapezoidal velocity profile shared by all joints (the
joint with the tightest limit sets the pace) that starts and ends at rest. Sampled points lie
on the checked segments, so the trajectory is as collision-free as the path.
"""

from dataclasses import dataclass
import math

import numpy as np


@dataclass(frozen=True)
class Trajectory:
    """Timed joint trajectory: positions and velocities at strictly increasing times."""

    times: np.ndarray  # (M,) [s] from the start, strictly increasing, times[0] = 0
    positions: np.ndarray  # (M, n)
    velocities: np.ndarray  # (M, n)

    @property
    def duration(self) -> float:
        """Return the time of the last point [s]."""
        return float(self.times[-1]) if len(self.times) else 0.0


def _trapezoid(length: float, velocity: float, acceleration: float):
    """Return the duration, accel time and peak speed of a rest-to-rest move of ``length``."""
    t_accel = velocity / acceleration
    if acceleration * t_accel ** 2 >= length:  # Triangle: never reaches cruise velocity.
        t_accel = math.sqrt(length / acceleration)
        return 2.0 * t_accel, t_accel, acceleration * t_accel
    return length / velocity + t_accel, t_accel, velocity


def _segment_limits(delta: np.ndarray, velocity_limits: np.ndarray,
                    acceleration_limit: float):
    """Return the bounds of s-dot and s-ddot along q_a + s·delta, s in [0, 1], from the limits."""
    moving = np.abs(delta) > 1e-15
    if not np.any(moving):
        return None
    magnitude = np.abs(delta[moving])
    return (float(np.min(velocity_limits[moving] / magnitude)),
            float(acceleration_limit / magnitude.max()))


def segment_duration(q_a: np.ndarray, q_b: np.ndarray, velocity_limits: np.ndarray,
                     acceleration_limit: float) -> float:
    """Return the duration [s] of the rest-to-rest move q_a -> q_b that time_parameterize gives."""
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
