# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""What a Jazzy joint_trajectory_controller refuses, and how it executes what it accepts.

``validate_trajectory`` applies the controller's ``validate_trajectory_msg`` checks in its order
and returns its log line as the reason. ``EmulatedController`` is its update loop for a
position-controlled arm whose hardware reports positions and velocities and follows the command
exactly: a new trajectory takes effect at the next update, starting from the state measured
then; every update writes the trajectory sampled one period ahead, as the controller does.
No rclpy here: times are seconds on the controller's clock.
"""

from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..execution.interpolation import KinematicState, Knots, sample_knots

# The controller compares the last point's velocities against float's epsilon.
FLOAT_EPSILON = float(np.finfo(np.float32).eps)


@dataclass(frozen=True)
class TrajectoryPoint:
    """One JointTrajectoryPoint as plain data (an empty tuple: the field is absent)."""

    time_from_start: float  # [s]
    positions: Tuple[float, ...] = ()
    velocities: Tuple[float, ...] = ()
    accelerations: Tuple[float, ...] = ()
    effort: Tuple[float, ...] = ()


@dataclass(frozen=True)
class Trajectory:
    """One JointTrajectory message as plain data."""

    joint_names: Tuple[str, ...]
    points: Tuple[TrajectoryPoint, ...]
    stamp: float = 0.0  # header.stamp on the controller's clock [s]; 0: start at first sample


@dataclass(frozen=True)
class Refusal:
    """A message the controller refused: when it arrived and the controller's log line."""

    time: float  # [s]
    reason: str


@dataclass(frozen=True)
class CommandStep:
    """The state one update commanded."""

    time: float  # the update's time [s]
    positions: np.ndarray  # (n,)
    velocities: np.ndarray  # (n,)
    accelerations: np.ndarray  # (n,)


def _field_mismatch(count: int, values: Sequence[float], name: str, index: int,
                    allow_empty: bool) -> Optional[str]:
    if allow_empty and not values:
        return None
    if len(values) != count:
        return (f'Mismatch between joint_names size ({count}) and {name} ({len(values)}) at '
                f'point #{index}.')
    return None


def validate_trajectory(trajectory: Trajectory, now: float, joints: Sequence[str],
                        allow_partial_joints_goal: bool = False,
                        allow_nonzero_velocity_at_trajectory_end: bool = False
                        ) -> Optional[str]:
    """Return why the controller refuses ``trajectory`` arriving at ``now``, or None.

    The checks and their order are those of ``validate_trajectory_msg`` for a controller
    with position command interfaces and ``allow_integration_in_goal_trajectories`` false.

    Args:
        trajectory: the message.
        now: the controller's clock when the message arrives [s].
        joints: the controller's joints.
        allow_partial_joints_goal: the controller parameter of that name.
        allow_nonzero_velocity_at_trajectory_end: the controller parameter of that name.

    Returns:
        None when accepted, else the controller's error message.
    """
    names = trajectory.joint_names
    points = trajectory.points
    if not allow_partial_joints_goal and len(names) != len(joints):
        return "Joints on incoming trajectory don't match the controller joints."
    if not names:
        return 'Empty joint names on incoming trajectory.'
    if not points:
        return 'Empty trajectory received.'
    for name in names:
        if name not in joints:
            return f"Incoming joint {name} doesn't match the controller's joints."
    if not allow_nonzero_velocity_at_trajectory_end:
        for i, velocity in enumerate(points[-1].velocities):
            if abs(velocity) > FLOAT_EPSILON:
                return (f'Velocity of last trajectory point of joint {names[i]} is not zero: '
                        f'{velocity:.15f}')
    if trajectory.stamp != 0.0:
        end = trajectory.stamp + points[-1].time_from_start
        if end < now:
            return (f'Received trajectory with non-zero start time ({trajectory.stamp:f}) '
                    f'that ends in the past ({end:f})')
    previous = 0.0
    for i, point in enumerate(points):
        if i > 0 and point.time_from_start <= previous:
            return (f'Time between points {i - 1} and {i} is not strictly increasing, it is '
                    f'{previous:f} and {point.time_from_start:f} respectively')
        previous = point.time_from_start
        for values, name, allow_empty in ((point.positions, 'positions', False),
                                          (point.velocities, 'velocities', True),
                                          (point.accelerations, 'accelerations', True)):
            reason = _field_mismatch(len(names), values, name, i, allow_empty)
            if reason is not None:
                return reason
        if point.effort:
            return ("Trajectories with effort fields are only supported for controllers "
                    "using the 'effort' command interface.")
    return None


@dataclass
class _Active:
    """The trajectory being executed, in the controller's joint order."""

    knots: Knots
    end_time: float  # time of the last point [s]


@dataclass
class EmulatedController:
    """A Jazzy joint_trajectory_controller on a position-controlled arm that tracks exactly.

    Call ``receive`` when a message arrives and ``update`` once per control cycle; the
    command ``update`` returns is what the arm does (and what its ``joint_states`` report).
    """

    joints: Tuple[str, ...]
    initial_positions: np.ndarray  # (n,)
    update_period: float = 0.004  # [s], 1 / the controller manager's update rate
    allow_partial_joints_goal: bool = False
    allow_nonzero_velocity_at_trajectory_end: bool = False
    # False (the default): start a new trajectory from the measured state, which has no
    # accelerations; True: from the last command and its time.
    interpolate_from_desired_state: bool = False
    # How many of the newest command steps ``steps`` keeps (None: all of them).
    keep_steps: Optional[int] = None
    refusals: List[Refusal] = field(default_factory=list)
    accepted: List[Tuple[float, Trajectory]] = field(default_factory=list)
    steps: List[CommandStep] = field(default_factory=list)

    def __post_init__(self):
        """Hold the initial positions at rest, as the controller does on activation."""
        self.joints = tuple(self.joints)
        self._command = KinematicState.at_rest(np.asarray(self.initial_positions, float))
        self._pending: Optional[Tuple[Trajectory, float]] = None  # and its arrival
        self._active: Optional[_Active] = None
        self._time: Optional[float] = None

    @property
    def command(self) -> KinematicState:
        """Return the last commanded state (positions, velocities, accelerations)."""
        return self._command

    @property
    def command_time(self) -> Optional[float]:
        """Return the time the last command is for [s] (one period past the last update)."""
        return None if self._time is None else self._time + self.update_period

    def receive(self, trajectory: Trajectory, now: float) -> Optional[str]:
        """Validate a message arriving at ``now``; accepted, it replaces the pending one.

        An update run since ``now`` (its process took the message late) did not see it: the
        next update starts it back at ``now``, as a controller taking it in time would have.

        Returns:
            None when accepted, else the reason it was refused (also recorded).
        """
        reason = validate_trajectory(trajectory, now, self.joints,
                                     self.allow_partial_joints_goal,
                                     self.allow_nonzero_velocity_at_trajectory_end)
        if reason is not None:
            self.refusals.append(Refusal(now, reason))
            return reason
        self._pending = (trajectory, now)
        self.accepted.append((now, trajectory))
        return None

    def update(self, now: float) -> KinematicState:
        """Run one control cycle at ``now``: take a pending trajectory, sample, command.

        Returns:
            The commanded state (also recorded in ``steps``).
        """
        if self._pending is not None:
            self._active = self._start(self._pending[0], *self._start_of_pending(now))
            self._pending = None
        if self._active is not None:
            # The controller writes the setpoint of the next cycle, one period ahead.
            q, v, a = sample_knots(self._active.knots, np.array([now + self.update_period]))
            self._command = KinematicState(q[0], v[0], a[0])
        self._time = now
        self.steps.append(CommandStep(now, self._command.positions.copy(),
                                      self._command.velocities.copy(),
                                      self._command.accelerations.copy()))
        if self.keep_steps is not None and len(self.steps) > 2 * self.keep_steps:
            del self.steps[:len(self.steps) - self.keep_steps]  # trimmed in batches
        return self._command

    def pending_start(self) -> Optional[KinematicState]:
        """Return the state the pending trajectory starts from at the next update, if any.

        The command now, or, for a message that arrived before the last update (taken late),
        the command for its arrival.
        """
        return None if self._pending is None else self._start_of_pending(None)[1]

    def _start_of_pending(self, now: Optional[float]) -> Tuple[float, KinematicState]:
        """Return when and from which state the pending trajectory starts, taken at ``now``.

        A message that arrived before the last update starts back at its arrival, from the
        command for then; else at ``now`` from the command (which does not depend on ``now``).
        """
        _, arrival = self._pending
        if self._time is not None and arrival < self._time:
            return arrival, self._state_at(arrival)
        return now, self._command

    def _state_at(self, when: float) -> KinematicState:
        """Return what the controller commanded for ``when``, a time since its last update."""
        if self._active is None:
            return self._command
        q, v, a = sample_knots(self._active.knots, np.array([when]))
        return KinematicState(q[0], v[0], a[0])

    def finished(self, now: float) -> bool:
        """Return True when nothing is pending and the active trajectory (if any) has ended."""
        return self._pending is None and (self._active is None
                                          or now + self.update_period >= self._active.end_time)

    def _start(self, trajectory: Trajectory, now: float, held: KinematicState) -> _Active:
        """Return the trajectory as knots from ``held``, the state at its first sample ``now``."""
        n = len(self.joints)
        m = len(trajectory.points)
        order = [trajectory.joint_names.index(j) if j in trajectory.joint_names else -1
                 for j in self.joints]
        positions = np.zeros((m + 1, n))
        velocities = np.zeros((m + 1, n))
        accelerations = np.zeros((m + 1, n))
        has_v = np.zeros(m + 1, dtype=bool)
        has_a = np.zeros(m + 1, dtype=bool)
        for k, point in enumerate(trajectory.points, start=1):
            # Joints the message leaves out hold their commanded position at rest.
            positions[k] = [point.positions[i] if i >= 0 else held.positions[j]
                            for j, i in enumerate(order)]
            if point.velocities:
                velocities[k] = [point.velocities[i] if i >= 0 else 0.0 for i in order]
                has_v[k] = True
            if point.accelerations:
                accelerations[k] = [point.accelerations[i] if i >= 0 else 0.0 for i in order]
                has_a[k] = True
        start = trajectory.stamp if trajectory.stamp != 0.0 else now
        times = start + np.array([p.time_from_start for p in trajectory.points])
        if self.interpolate_from_desired_state and self._time is not None:
            knot0_time = min(self._time, now)
            positions[0], velocities[0] = held.positions, held.velocities
            accelerations[0] = held.accelerations
        else:
            # The measured state: the last command reached, with no acceleration interface.
            knot0_time = now
            positions[0], velocities[0] = held.positions, held.velocities
        # The measured state has velocities; its missing accelerations count as zeros.
        has_v[0] = has_a[0] = True
        knots = Knots(np.concatenate(([knot0_time], times)), positions, velocities,
                      accelerations, has_v, has_a)
        return _Active(knots, float(times[-1]))
