# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""What the node tells the controller, and how it follows the arm: no rclpy.

The node keeps the motion it last commanded (``CommandedMotion``). A stop brakes on that
motion's path within the limits; a plan that follows a stop starts at the stop point and is
published behind the rest of the brake, so the command never jumps; the execution monitor
turns joint states into ``executing``, ``succeeded`` and ``aborted``.

Every message continues the state the controller has when it takes it: a plan starts where
the last command leaves the arm (``plan_start``), a stop goes out only while the moment it
was computed for is recent (``on_time``), and a plan goes out only behind the command it
continues (``continues``).
"""

from typing import NamedTuple, Optional, Tuple

import numpy as np

from ..execution.braking import path_stop, stop_point, StopPoint
from ..execution.commanded import CommandedMotion
from ..execution.interpolation import KinematicState
from ..execution.limits import joint_limits, JointLimits  # noqa: F401 (the node's one way)
from ..execution.monitor import ExecutionMonitor

# A measured arm slower than this in every joint is at rest: it needs no brake [rad/s].
AT_REST_SPEED = 1e-4
# How much later than its publication a controller may start a trajectory, as the node sees
# it over DDS [s]: on a loaded machine messages and joint states arrive a few hundred ms late,
# and an arm on its path but that late is not off it.
START_LATENCY = 0.5
# How far a measured state is carried on to the moment its stop is computed for [s]: joint
# states come late under load; beyond this, the velocity measured is no guide.
MEASURED_LOOKAHEAD = 0.5
# Longest time from the moment a stop is computed for to its publication [s]. A controller
# that takes a stop later starts it from a state further along; within this it brakes from
# there within the velocity limits, beyond it the stop is computed again.
PUBLISH_WINDOW = 0.02
# Times a stop is computed again while the node's thread is kept from publishing it in time;
# the last one goes out late rather than not at all.
PUBLISH_ATTEMPTS = 20
# Longest lead of a stop [s]: a stop is computed for the moment it will be published, as far
# ahead as computing the last one took (a loaded machine takes longer than the window).
MAX_LEAD = 0.25
# Largest distance between a plan's start and the stop point it is published behind [rad].
SAME_POINT = 1e-6
# A brake this close to its end [s] counts as ended: the plan behind it goes out.
REST_SLACK = 1e-3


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
          bounds: Tuple[np.ndarray, np.ndarray]) -> Optional[Brake]:
    """Return the stop of a motion that has not ended at ``now``, or None when it has.

    The stop runs on the motion's own path (``path_stop``), where it was verified free. A
    motion slow at ``now`` is stopped too: it may move again (a plan leaving its stop
    point, a waypoint's blend), and only a stop keeps the arm where a new plan starts.

    Args:
        motion: what the controller was last told.
        limits: the joints' velocity, acceleration and jerk limits.
        now: the time [s], on the motion's clock.
        bounds: the joints' (lower, upper) position limits, which the stop points keep.
    """
    if motion is None or now >= motion.end_time:
        return None
    start = controller_start(motion, motion.trajectory.positions[-1], now)
    on_path = _within(Brake(path_stop(motion, start, now, limits), start, now), bounds)
    if _keeps(on_path, limits, bounds):
        return on_path
    # The controller's quintics between points near a joint limit can pass it by micro-
    # radians: such a stop goes along the velocity instead.
    return _within(Brake(stop_point(start, limits), start, now), bounds)


def _keeps(brake_: Brake, limits: JointLimits, bounds: Tuple[np.ndarray, np.ndarray],
           step: float = 2e-3) -> bool:
    """Return whether the brake as the controller runs it keeps position and velocity limits."""
    lower, upper = bounds
    t = np.linspace(0.0, brake_.stop.time, int(np.ceil(brake_.stop.time / step)) + 2)
    q, v, _ = brake_.stop.trajectory.sample_many(t, brake_.start)
    return bool(np.all(q >= lower) and np.all(q <= upper) and
                np.all(np.abs(v) <= np.maximum(limits.velocity,
                                               np.abs(brake_.start.velocities))))


def _within(brake_: Brake, bounds: Tuple[np.ndarray, np.ndarray]) -> Brake:
    """Return the brake with its points inside the joint limits (clipped points)."""
    lower, upper = bounds
    stop = brake_.stop
    positions = np.clip(stop.trajectory.positions, lower, upper)
    if np.array_equal(positions, stop.trajectory.positions):
        return brake_
    points = type(stop.trajectory)(stop.trajectory.times, positions,
                                   stop.trajectory.velocities, stop.trajectory.accelerations)
    rest = KinematicState.at_rest(positions[-1])
    return brake_._replace(stop=type(stop)(rest, stop.time, points))


def brake_measured(state: Optional[KinematicState], limits: JointLimits, now: float,
                   bounds: Tuple[np.ndarray, np.ndarray],
                   measured_at: Optional[float] = None) -> Optional[Brake]:
    """Return the stop of an arm measured at ``state`` (accelerations unknown: zero).

    None when it is at rest or nothing was measured. A measured speed beyond the velocity
    limits is not believed (a jump in the joint states): it is taken at the limit. A state
    measured at ``measured_at``, before ``now``, is carried on at its velocity to ``now``
    (at most ``MEASURED_LOOKAHEAD``): the arm has not waited at it, and a stop behind it
    would drive the arm back.
    """
    if state is None:
        return None
    velocities = np.clip(state.velocities, -limits.velocity, limits.velocity)
    positions = np.asarray(state.positions, dtype=float)
    if measured_at is not None and np.all(np.isfinite(velocities)):
        positions = positions + velocities * float(np.clip(now - measured_at, 0.0,
                                                           MEASURED_LOOKAHEAD))
    start = KinematicState(positions, velocities, np.zeros_like(positions))
    if not np.all(np.isfinite(start.velocities)) or \
            float(np.max(np.abs(start.velocities))) <= AT_REST_SPEED:
        return None
    return _within(Brake(stop_point(start, limits), start, now), bounds)


class PlanStart(NamedTuple):
    """Where a plan starts, at rest, and the stop to publish before it is planned."""

    positions: np.ndarray  # (n,)
    brake: Optional[Brake]  # None: the arm is not moved by a command to cut short
    why: str  # 'stop point' (of a brake already sent), 'brake', 'hold', 'measured'


def plan_start(motion: Optional[CommandedMotion], brake_: Optional[Brake], following: bool,
               snapshot: np.ndarray, measured: Optional[KinematicState], limits: JointLimits,
               now: float, bounds: Tuple[np.ndarray, np.ndarray]) -> PlanStart:
    """Return where a plan starts: where the last command leaves the arm, at rest.

    While this node commands the arm (``following``), the command is where the controller
    is, and a joint state (measured earlier, received later) is not: a stop already sent
    brings the arm to its point; a motion that has not ended is stopped now, along its
    command; an ended one holds its last point. Otherwise a moving measured arm is stopped
    from its newest state, and an arm at rest starts at the goal's snapshot.

    Args:
        motion: what the controller was last told, None before anything.
        brake_: the stop among it that a plan must follow, None when there is none.
        following: whether the last command drives the planned joints (a trajectory of this
            node runs or a stop of it was sent).
        snapshot: the planned joints' positions when the goal arrived (n,).
        measured: the newest measured state, None when its velocities are not known.
        limits: the joints' velocity, acceleration and jerk limits.
        now: the time [s], on the motion's clock.
        bounds: the joints' (lower, upper) position limits, which stop points keep.
    """
    if following and brake_ is not None:
        return PlanStart(brake_.stop.state.positions.copy(), None, 'stop point')
    if following and motion is not None:
        stop = brake(motion, limits, now, bounds)
        if stop is not None:
            return PlanStart(stop.stop.state.positions.copy(), stop, 'brake')
        return PlanStart(motion.state_at(now).positions.copy(), None, 'hold')
    stop = brake_measured(measured, limits, now, bounds)
    if stop is not None:
        return PlanStart(stop.stop.state.positions.copy(), stop, 'brake')
    return PlanStart(np.asarray(snapshot, dtype=float).copy(), None, 'measured')


def on_time(computed_for: float, now: float) -> bool:
    """Return whether a stop computed for the moment ``computed_for`` may go out at ``now``.

    Within the window either side: a stop published early starts from a state the arm has
    not reached yet, as one published late starts from a state it has left.
    """
    return abs(now - computed_for) <= PUBLISH_WINDOW


def next_lead(lead: float, took: float) -> float:
    """Return how far ahead the next stop is computed [s], from how long this one ``took``.

    It follows a slower machine at once and a faster one by halves.
    """
    return float(min(MAX_LEAD, max(took, 0.5 * lead)))


def continues(start: np.ndarray, brake_: Optional[Brake], motion: Optional[CommandedMotion],
              now: float) -> bool:
    """Return whether a plan starting at rest at ``start`` may be published at ``now``.

    Behind a stop it must start at the stop point (it is published behind the brake's
    rest); without one, the last command must have ended, else the arm is still moving
    along it and the plan would start from a state it has left.
    """
    if brake_ is not None:
        return bool(np.max(np.abs(brake_.stop.state.positions - start)) <= SAME_POINT)
    return motion is None or now >= motion.end_time


def wait_behind(brake_: Optional[Brake], now: float) -> float:
    """Return how long a plan that starts at a stop point waits before it goes out [s].

    Until the brake has brought the arm to rest (0 without a brake, or when it has). Sent
    while the brake runs, the plan would have to repeat the brake's points still ahead,
    timed from where the node believes the controller is along them; a controller that took
    the brake a few milliseconds off that belief then runs them faster, past the velocity
    limits where the arm was braked from near them.
    """
    if brake_ is None:
        return 0.0
    remaining = brake_.rest_time - now
    return remaining if remaining > REST_SLACK else 0.0


def monitor(motion: CommandedMotion, settings: ExecutionSettings) -> ExecutionMonitor:
    """Return the execution monitor of a published motion."""
    return ExecutionMonitor(motion.trajectory, motion.start, motion.took_effect,
                            settings.path_tolerance, settings.goal_tolerance,
                            settings.goal_time_tolerance, settings.stopped_velocity_tolerance,
                            start_latency=START_LATENCY)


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
