# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""What the node tells the controller, and how it follows the arm: no rclpy.

The node keeps the motion it last commanded (``CommandedMotion``). A stop brakes along that
motion within the limits; a plan that follows a stop starts at the stop point and is
published behind the rest of the brake, so the command never jumps; the execution monitor
turns joint states into ``executing``, ``succeeded`` and ``aborted``.
"""

from typing import NamedTuple, Optional, Tuple

import numpy as np

from ..execution.braking import stop_point, StopPoint
from ..execution.commanded import CommandedMotion
from ..execution.interpolation import KinematicState, PointTrajectory
from ..execution.limits import joint_limits, JointLimits  # noqa: F401 (the node's one way)
from ..execution.monitor import ExecutionMonitor

# A command slower than this in every joint is at rest: it needs no brake [rad/s].
AT_REST_SPEED = 1e-4


class ExecutionSettings(NamedTuple):
    """The node's execution parameters."""

    path_tolerance: float  # largest deviation from the command while moving [rad or m]
    goal_tolerance: float  # largest distance from the last point at rest [rad or m]
    goal_time_tolerance: float  # time after the end to come to rest there; 0: no limit [s]
    stopped_velocity_tolerance: float  # at rest below this speed [rad/s or m/s]
    stamp_on_node_clock: bool  # header.stamp: the node's clock, else 0 (start on receipt)


def controller_start(motion: Optional[CommandedMotion], positions: np.ndarray,
                     now: float) -> KinematicState:
    """Return the state a controller starts a new message from, at ``now``.

    A joint_trajectory_controller starts from its measured state, which has no
    accelerations: the commanded position and velocity, acceleration zero. Without a
    commanded motion, the arm rests at ``positions``.
    """
    if motion is None:
        return KinematicState.at_rest(positions)
    state = motion.state_at(now)
    return KinematicState(state.positions, state.velocities, np.zeros_like(state.positions))


class Brake(NamedTuple):
    """A stop sent to the controller: its point and when it took effect."""

    stop: StopPoint
    start: KinematicState  # the controller's state when the stop took effect
    took_effect: float  # [s], the node's clock

    @property
    def motion(self) -> CommandedMotion:
        """Return the braking motion as the controller runs it."""
        return CommandedMotion(self.stop.trajectory, self.start, self.took_effect)

    @property
    def rest_time(self) -> float:
        """Return when the arm comes to rest [s]."""
        return self.took_effect + self.stop.time


def brake(motion: Optional[CommandedMotion], limits: JointLimits, now: float,
          bounds: Tuple[np.ndarray, np.ndarray], measured: Optional[np.ndarray] = None
          ) -> Optional[Brake]:
    """Return the stop of a motion that still moves at ``now``, or None when it is at rest.

    Args:
        motion: what the controller was last told.
        limits: the joints' velocity, acceleration and jerk limits.
        now: the time [s], on the motion's clock.
        bounds: the joints' (lower, upper) position limits, which the stop point keeps.
        measured: the newest measured positions (n,): the controller brakes from where the
            arm is, which may differ from the command (a message taken late, or not at all).
    """
    if motion is None or now >= motion.end_time:
        return None
    start = controller_start(motion, motion.trajectory.positions[-1], now)
    if measured is not None:
        start = KinematicState(np.asarray(measured, dtype=float), start.velocities,
                               start.accelerations)
    if float(np.max(np.abs(start.velocities))) <= AT_REST_SPEED:
        return None
    return _within(Brake(stop_point(start, limits), start, now), bounds)


def _within(brake_: Brake, bounds: Tuple[np.ndarray, np.ndarray]) -> Brake:
    """Return the brake with its stop point inside the joint limits (a clipped point)."""
    lower, upper = bounds
    stop = brake_.stop
    q = np.clip(stop.state.positions, lower, upper)
    if np.array_equal(q, stop.state.positions):
        return brake_
    point = type(stop.trajectory)(stop.trajectory.times, q[None].copy(),
                                  stop.trajectory.velocities, stop.trajectory.accelerations)
    return brake_._replace(stop=type(stop)(KinematicState.at_rest(q), stop.time, point))


def brake_measured(state: Optional[KinematicState], limits: JointLimits, now: float,
                   bounds: Tuple[np.ndarray, np.ndarray]) -> Optional[Brake]:
    """Return the stop of an arm measured at ``state`` (accelerations unknown: zero).

    None when it is at rest or nothing was measured. A measured speed beyond the velocity
    limits is not believed (a jump in the joint states): it is taken at the limit.
    """
    if state is None:
        return None
    velocities = np.clip(state.velocities, -limits.velocity, limits.velocity)
    start = KinematicState(state.positions, velocities, np.zeros_like(state.positions))
    if not np.all(np.isfinite(start.velocities)) or \
            float(np.max(np.abs(start.velocities))) <= AT_REST_SPEED:
        return None
    return _within(Brake(stop_point(start, limits), start, now), bounds)


def after_brake(brake_: Optional[Brake], plan: PointTrajectory, now: float
                ) -> PointTrajectory:
    """Return a plan that starts at rest at a stop point, published behind the brake.

    While the brake still runs at ``now``, the stop point comes first at the brake's
    remaining time, and the plan follows it: the controller finishes the same brake (the
    quintic to a point at rest is fixed by its ends) and goes on without a jump.
    """
    remaining = 0.0 if brake_ is None else brake_.rest_time - now
    if remaining <= 1e-3:
        return plan
    stop = brake_.stop.trajectory
    return PointTrajectory(
        np.concatenate(([remaining], remaining + plan.times)),
        np.vstack((stop.positions, plan.positions)),
        np.vstack((stop.velocities, plan.velocities)),
        np.vstack((stop.accelerations, plan.accelerations)))


def monitor(motion: CommandedMotion, settings: ExecutionSettings) -> ExecutionMonitor:
    """Return the execution monitor of a published motion."""
    return ExecutionMonitor(motion.trajectory, motion.start, motion.took_effect,
                            settings.path_tolerance, settings.goal_tolerance,
                            settings.goal_time_tolerance, settings.stopped_velocity_tolerance)


class Following:
    """One published trajectory followed through the joint states, its news said once each."""

    def __init__(self, seq: int, joint_names, monitor_: ExecutionMonitor):
        """Follow goal ``seq``'s trajectory over ``joint_names`` with ``monitor_``."""
        self.seq = seq
        self.joint_names = tuple(joint_names)
        self.monitor = monitor_
        self._said: Optional[str] = None
        self._last: Optional[Tuple[float, np.ndarray]] = None  # (time, positions)
        self.last_state: Optional[KinematicState] = None  # the newest measured state

    def update(self, when: float, positions, velocities):
        """Take one joint state; return its ExecutionStatus when it is news, else None.

        Args:
            when: the state's time [s], on the clock of the commanded motion.
            positions: joint positions by name (a state lacking a followed joint is skipped).
            velocities: joint velocities by name; where they are missing, they are
                differenced from the previous state.
        """
        if any(n not in positions for n in self.joint_names) or \
                when < self.monitor.took_effect:
            return None  # measured before the trajectory went out: says nothing of it
        q = np.array([positions[n] for n in self.joint_names], dtype=float)
        if all(n in velocities for n in self.joint_names):
            v = np.array([velocities[n] for n in self.joint_names], dtype=float)
        elif self._last is not None and when > self._last[0]:
            v = (q - self._last[1]) / (when - self._last[0])
        else:
            v = np.full(len(q), np.inf)  # unknown: not at rest
        self._last = (when, q)
        self.last_state = KinematicState(q, v, np.zeros_like(q))
        status = self.monitor.update(when, q, v)
        if status.state == self._said:
            return None
        self._said = status.state
        return status
