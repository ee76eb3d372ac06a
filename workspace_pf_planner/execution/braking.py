# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Stop a moving arm along its motion within its limits.

A Jazzy joint_trajectory_controller moves from the state it has when it first samples a
new trajectory to the first point with the quintic of their positions, velocities and
accelerations. One point at rest, far enough along the current motion and late enough,
therefore brakes the arm within its limits; a plan that begins at that point continues
from it (``supervisor.execution.after_brake`` publishes it behind the brake).
``StopPoint`` is that point. The braking quintic leaves the motion's path where the path
curves within the braking distance; it is not checked against the obstacles (a stop is
what the arm does when the path ahead is no longer known to be free).
"""

from dataclasses import dataclass

import numpy as np

from .interpolation import KinematicState, PointTrajectory, segment_state
from .limits import JointLimits

# Samples of the braking quintic where its limits are measured.
_BRAKE_SAMPLES = 64
# Growth of the braking time while the quintic exceeds a limit.
_GROWTH = 1.02
_SEARCH_STEPS = 300


@dataclass(frozen=True)
class StopPoint:
    """Where and when the arm comes to rest, and the one-point trajectory that takes it there."""

    state: KinematicState  # at rest
    time: float  # time_from_start of the point [s]
    trajectory: PointTrajectory  # one point: positions, zero velocity and acceleration


def _braking_motion(state: KinematicState, duration: float, count: int = _BRAKE_SAMPLES):
    """Return times, positions, velocities, accelerations of the quintic brake over ``duration``.

    The rest position makes the quintic's fifth-order term vanish (a quartic): the arm keeps
    its velocity direction, and the acceleration falls smoothly to zero at the end.
    """
    q0, v0, a0 = state.positions, state.velocities, state.accelerations
    q1 = q0 + v0 * duration / 2.0 + a0 * duration ** 2 / 12.0
    t = np.linspace(0.0, duration, count + 1)[:, None]
    zeros = np.zeros_like(q0)
    q, v, a = segment_state(q0, v0, a0, q1, zeros, zeros, duration, t, 5)
    return t[:, 0], q1, q, v, a


def _excess(state: KinematicState, limits: JointLimits, duration: float) -> float:
    """Return the largest ratio of the brake over ``duration`` to its bounds (<= 1: within).

    The bounds sit slightly under the limits, since the peaks fall between the samples; a
    measured state may already exceed a limit, and the brake must then not exceed it further.
    """
    t, _, _, v, a = _braking_motion(state, duration)
    jerk = np.diff(a, axis=0) / np.diff(t)[:, None]
    v_bound = np.maximum(0.99 * limits.velocity, np.abs(state.velocities))
    a_bound = np.maximum(0.99 * limits.acceleration, np.abs(state.accelerations))
    return float(max(np.max(np.abs(v) / v_bound), np.max(np.abs(a) / a_bound),
                     np.max(np.abs(jerk) / (0.98 * limits.jerk))))


def stop_point(state: KinematicState, limits: JointLimits, min_duration: float = 0.05
               ) -> StopPoint:
    """Return the point where the arm at ``state`` comes to rest within its limits.

    The controller's quintic from ``state`` to the point (zero velocity and acceleration at
    ``time``) is the braking motion. Its time is the smallest found, from below, that keeps
    every joint's velocity, acceleration and jerk within the limits; with no acceleration
    it brakes in a straight line along the velocity, to ``q + v T / 2``.

    Args:
        state: the commanded state when the stop takes effect (``state_at``).
        limits: per-joint limits.
        min_duration: shortest braking time [s]; a point must lie in the future.

    Returns:
        The StopPoint.
    """
    v0 = np.abs(state.velocities)
    a0 = np.abs(state.accelerations)
    # The quartic brake of a constant velocity peaks at 1.5 v / T in acceleration and at
    # 6 v / T^2 + 4 a / T in jerk (at its start): the first guess meets both.
    guess = max(min_duration,
                float(np.max(1.5 * v0 / limits.acceleration)),
                float(np.max(np.sqrt(6.0 * v0 / limits.jerk))),
                float(np.max(4.0 * a0 / limits.jerk)))
    # The excess falls with the time until, when accelerating, the velocity overshoot
    # grows: search upwards and keep the best.
    best, best_excess = guess, np.inf
    duration = guess
    for _ in range(_SEARCH_STEPS):
        excess = _excess(state, limits, duration)
        if excess < best_excess:
            best, best_excess = duration, excess
        if excess <= 1.0:
            break
        duration *= _GROWTH
    duration = best
    _, q1, _, _, _ = _braking_motion(state, duration, 1)
    rest = KinematicState.at_rest(q1)
    zeros = np.zeros((1, q1.size))
    point = PointTrajectory(np.array([duration]), q1[None].copy(), zeros, zeros.copy())
    return StopPoint(rest, float(duration), point)
