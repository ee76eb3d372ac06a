# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Stop a moving arm along its motion within its limits.

A Jazzy joint_trajectory_controller moves from the state it has when it first samples a
new trajectory to the first point with the quintic of their positions, velocities and
accelerations. A commanded motion is stopped on its own path (``path_stop``): points of
the same path, slowed down to rest, so the arm stays where the motion was verified free; a
plan that begins at the stop point goes out once the arm rests there
(``supervisor.execution.wait_behind``). An arm whose motion is not known (measured only) is
stopped by one point at rest along its velocity (``stop_point``), a quintic that leaves
the path where the path curves.
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .commanded import CommandedMotion
from .interpolation import KinematicState, PointTrajectory, segment_state
from .limits import JointLimits

# Samples of the braking quintic where its limits are measured.
_BRAKE_SAMPLES = 64
# Growth of the braking time while the quintic exceeds a limit.
_GROWTH = 1.02
_SEARCH_STEPS = 300


# Share of the braking time before the first point of a path stop: the controller's quintic
# from its state to that point absorbs a stop taken a little late, where a near point would
# make it brake and speed up again.
_FIRST_SHARE = 1.0 / 3.0
# Largest time between the later points of a path stop [s]: the controller's quintics
# between points of the path slowed down stay on it.
_POINT_SPACING = 0.02
# Samples of the slowed path where a path stop's limits are measured.
_PATH_SAMPLES = 100
# Braking times a path stop tries at once, growing by _PATH_GROWTH, then the same number
# between the first that keeps the limits and the one before: a stop must be computed
# well within the window it is published in, so the candidates are measured in batches.
_PATH_CANDIDATES = 10
_PATH_GROWTH = 1.15
# How far a path stop may go beyond the acceleration and jerk limits: a motion timed at its
# limits on a curve cannot shed the curve's acceleration at once, and only a long stop on
# it keeps them exactly; beyond this share the arm is stopped along its velocity instead.
_PATH_LIMIT_SHARE = 1.1


@dataclass(frozen=True)
class StopPoint:
    """Where and when the arm comes to rest, and the trajectory that takes it there."""

    state: KinematicState  # at rest
    time: float  # time_from_start of the last point [s]
    trajectory: PointTrajectory  # ends at the stop: positions, zero velocity and acceleration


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
    guess = _first_guess(state, limits, min_duration)
    # The excess falls with the time until, when accelerating, the velocity overshoot
    # grows: search upwards and keep the best.
    duration = _search(lambda T: _excess(state, limits, T), guess)
    _, q1, _, _, _ = _braking_motion(state, duration, 1)
    rest = KinematicState.at_rest(q1)
    zeros = np.zeros((1, q1.size))
    point = PointTrajectory(np.array([duration]), q1[None].copy(), zeros, zeros.copy())
    return StopPoint(rest, float(duration), point)


def _first_guess(state: KinematicState, limits: JointLimits, min_duration: float) -> float:
    """Return a braking time [s] under which no brake of ``state`` keeps the limits."""
    v0 = np.abs(state.velocities)
    a0 = np.abs(state.accelerations)
    # The quartic brake of a constant velocity peaks at 1.5 v / T in acceleration and at
    # 6 v / T^2 + 4 a / T in jerk (at its start): the first guess meets both.
    return max(min_duration,
               float(np.max(1.5 * v0 / limits.acceleration)),
               float(np.max(np.sqrt(6.0 * v0 / limits.jerk))),
               float(np.max(4.0 * a0 / limits.jerk)))


def _search(excess, guess: float) -> float:
    """Return the braking time from ``guess`` upwards whose ``excess(T)`` first keeps the limits.

    The best one found when none does.
    """
    best, best_excess = guess, np.inf
    duration = guess
    for _ in range(_SEARCH_STEPS):
        value = excess(duration)
        if value < best_excess:
            best, best_excess = duration, value
        if value <= 1.0:
            break
        duration *= _GROWTH
    return best


def _slowdown(u: np.ndarray, duration: float):
    """Return the time along the path, its rate and the rate's derivative at ``u`` = t / T.

    ``duration`` broadcasts against ``u`` (a column of durations gives one row each).

    The rate falls from 1 to 0 as a cubic whose ends are flat (no step in acceleration at
    either end); the path advances by T / 2 in all.
    """
    offset = duration * (u - u ** 3 + 0.5 * u ** 4)
    rate = 1.0 - 3.0 * u ** 2 + 2.0 * u ** 3
    change = (-6.0 * u + 6.0 * u ** 2) / duration
    return offset, rate, change


def _slowed(motion: CommandedMotion, elapsed: float, duration, u: np.ndarray):
    """Return positions, velocities, accelerations of the motion's path slowed, at ``u`` = t / T.

    From ``elapsed`` on the motion, over ``duration`` (which broadcasts against ``u``): the
    same configurations, reached later. Each array is the broadcast shape plus the joints.
    """
    offset, rate, change = np.broadcast_arrays(*_slowdown(u, duration))
    q, v, a = motion.trajectory.sample_many((elapsed + offset).ravel(), motion.start)
    shape = offset.shape + (-1,)
    q, v, a = q.reshape(shape), v.reshape(shape), a.reshape(shape)
    return q, v * rate[..., None], a * (rate ** 2)[..., None] + v * change[..., None]


def _path_points(motion: CommandedMotion, elapsed: float, duration: float) -> PointTrajectory:
    """Return the points of the motion's path from ``elapsed`` slowed to rest over ``duration``."""
    first = _FIRST_SHARE * duration
    count = max(2, int(np.ceil((duration - first) / _POINT_SPACING)))
    t = np.linspace(first, duration, count + 1)
    q, v, a = _slowed(motion, elapsed, duration, t / duration)
    v[-1] = 0.0
    a[-1] = 0.0
    return PointTrajectory(t, q, v, a)


def path_stop(motion: CommandedMotion, start: KinematicState, now: float,
              limits: JointLimits, min_duration: float = 0.05) -> StopPoint:
    """Return the stop of ``motion`` at ``now`` on its own path, within the limits.

    The path ahead is the one the motion was verified on; the stop runs along it, slowed
    down to rest (the controller's quintics between the points follow it), and the braking
    time is the smallest found, from below, at which the slowed path keeps every joint's
    velocity limit and its acceleration and jerk limits to within ``_PATH_LIMIT_SHARE``;
    where no such time is found, the arm stops along its velocity (``stop_point``), within
    them. Before the first point the controller moves from ``start`` as it does for any
    message taken in motion; the first point lies a third of the braking time ahead, so that
    a stop taken a little late still brakes within the velocity limits. A motion nearer its
    end than the shortest brake is its own stop: the rest of its points.

    Args:
        motion: the commanded motion, not ended at ``now``.
        start: the controller's state when the stop takes effect (``controller_start``).
        now: the time [s], on the motion's clock.
        limits: per-joint limits.
        min_duration: shortest braking time [s].
    """
    elapsed = now - motion.took_effect
    remaining = motion.trajectory.duration - elapsed

    guess = _first_guess(start, limits, min_duration)
    duration = _shortest(motion, start, elapsed, limits, guess, 2.0 * remaining)
    if duration is None:
        if remaining < guess:
            return _rest_of(motion, elapsed)
        return stop_point(start, limits, min_duration)
    points = _path_points(motion, elapsed, duration)
    return StopPoint(KinematicState.at_rest(points.positions[-1]), float(duration), points)


def _shortest(motion: CommandedMotion, start: KinematicState, elapsed: float,
              limits: JointLimits, guess: float, longest: float) -> Optional[float]:
    """Return about the shortest braking time in [guess, longest] on the path, or None.

    Geometric steps up from ``guess``, then as many between the first within the limits
    and the one before it.
    """
    durations = guess * _PATH_GROWTH ** np.arange(_PATH_CANDIDATES)
    durations = durations[durations <= longest]
    for _ in range(2):
        if not len(durations):
            return None
        ok = _within_many(motion, start, elapsed, limits, durations)
        if not ok.any():
            return None
        first = int(np.argmax(ok))
        if first == 0:
            return float(durations[0])
        low, high = durations[first - 1], durations[first]
        durations = np.append(np.linspace(low, high, _PATH_CANDIDATES + 1)[1:-1], high)
    return float(durations[int(np.argmax(ok))]) if ok.any() else None


def _within_many(motion: CommandedMotion, start: KinematicState, elapsed: float,
                 limits: JointLimits, durations: np.ndarray) -> np.ndarray:
    """Return whether the path slowed over each of ``durations`` keeps the path stop's bounds."""
    T = durations[:, None]
    _, velocity, acceleration = _slowed(motion, elapsed, T,
                                        np.linspace(0.0, 1.0, _PATH_SAMPLES))
    jerk = np.diff(acceleration, axis=1) / (T / (_PATH_SAMPLES - 1))[:, :, None]
    v_bound = np.maximum(0.99 * limits.velocity, np.abs(start.velocities))
    a_bound = 0.99 * _PATH_LIMIT_SHARE * limits.acceleration
    j_bound = 0.98 * _PATH_LIMIT_SHARE * limits.jerk
    return ((np.abs(velocity) <= v_bound).all(axis=(1, 2))
            & (np.abs(acceleration) <= a_bound).all(axis=(1, 2))
            & (np.abs(jerk) <= j_bound).all(axis=(1, 2)))


def _rest_of(motion: CommandedMotion, elapsed: float) -> StopPoint:
    """Return the points of ``motion`` after ``elapsed``, timed from then: it ends at rest.

    The first one lies a third of the rest ahead, as a path stop's does.
    """
    trajectory = motion.trajectory
    remaining = trajectory.duration - elapsed
    ahead = trajectory.times > elapsed + _FIRST_SHARE * remaining
    ahead[-1] = True
    times = np.maximum(trajectory.times[ahead] - elapsed, 1e-3)
    rows = [None if field is None else field[ahead].copy()
            for field in (trajectory.velocities, trajectory.accelerations)]
    points = PointTrajectory(times, trajectory.positions[ahead].copy(), *rows)
    return StopPoint(KinematicState.at_rest(points.positions[-1]), float(times[-1]), points)
