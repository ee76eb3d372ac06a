# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Decide from measured joint states whether a published trajectory is executing as commanded.

The rules are those of the joint_trajectory_controller's action: before the last point, a
joint farther from the commanded position than its path tolerance aborts; after it, the arm
has succeeded once every joint is within its goal tolerance of the last point and slower
than the stopped velocity tolerance, and aborts when that has not happened within the goal
time tolerance (0: no limit, as in the controller).
"""

from dataclasses import dataclass
from typing import Iterable, Optional, Sequence, Union

import numpy as np

from ..exceptions import ParameterError
from .interpolation import KinematicState, PointTrajectory

EXECUTING, SUCCEEDED, ABORTED = 'executing', 'succeeded', 'aborted'

Tolerance = Union[float, Sequence[float], np.ndarray]
# Lags within the start latency at which the command is compared with the measurement.
_LAG_SAMPLES = 11


@dataclass(frozen=True)
class ExecutionStatus:
    """The state of an execution after a measurement."""

    state: str  # EXECUTING, SUCCEEDED or ABORTED
    reason: str  # why, in words ('' while executing)
    time: float  # the measurement's time [s]
    joint: Optional[int] = None  # the joint that aborted, if one did

    @property
    def done(self) -> bool:
        """Return whether the execution has ended (succeeded or aborted)."""
        return self.state != EXECUTING


def _tolerance(name: str, value: Tolerance, dof: int) -> np.ndarray:
    array = np.array(value, dtype=float).reshape(-1)
    if array.size == 1:
        array = np.full(dof, float(array[0]))
    if array.shape != (dof,) or not np.all(array > 0.0):
        raise ParameterError(f'{name}: expected one positive value or {dof}, got '
                             f'{array.tolist()}')
    return array


class ExecutionMonitor:
    """Follow one published trajectory through the measured joint states."""

    def __init__(self, trajectory: PointTrajectory, start: KinematicState, took_effect: float,
                 path_tolerance: Tolerance, goal_tolerance: Tolerance,
                 goal_time_tolerance: float, stopped_velocity_tolerance: float = 0.01,
                 start_latency: float = 0.1):
        """Keep the trajectory and the tolerances.

        Args:
            trajectory: the published trajectory.
            start: the controller's state when it took effect.
            took_effect: when it took effect [s], on the clock of the measurements.
            path_tolerance: largest deviation from the commanded position before the end,
                one for every joint or one per joint [rad or m].
            goal_tolerance: largest distance from the last point at the end [rad or m].
            goal_time_tolerance: time after the end within which the goal must be reached
                [s]; 0 waits as long as it takes.
            stopped_velocity_tolerance: the arm is at rest below this speed [rad/s].
            start_latency: how much later than ``took_effect`` the controller may have
                started the trajectory (delivery and its update period) [s].

        Raises:
            ParameterError: a tolerance of the wrong count or not positive.
        """
        dof = trajectory.positions.shape[1]
        self.trajectory, self.start, self.took_effect = trajectory, start, float(took_effect)
        self.path_tolerance = _tolerance('path_tolerance', path_tolerance, dof)
        self.goal_tolerance = _tolerance('goal_tolerance', goal_tolerance, dof)
        if goal_time_tolerance < 0.0 or stopped_velocity_tolerance <= 0.0:
            raise ParameterError('goal_time_tolerance must be >= 0 and '
                                 'stopped_velocity_tolerance > 0')
        self.goal_time_tolerance = float(goal_time_tolerance)
        self.stopped_velocity_tolerance = float(stopped_velocity_tolerance)
        self.start_latency = float(start_latency)
        self.end = self.took_effect + trajectory.duration
        self.status = ExecutionStatus(EXECUTING, '', self.took_effect)

    def update(self, time: float, positions, velocities) -> ExecutionStatus:
        """Take one measured joint state; return the execution's status (final ones stick)."""
        if self.status.done:
            return self.status
        q = np.asarray(positions, float)
        v = np.asarray(velocities, float)
        if time < self.end:
            # The controller takes a trajectory at its next update after it arrives: the
            # arm may run up to start_latency behind; the nearest of those commands counts.
            lags = np.linspace(0.0, self.start_latency, _LAG_SAMPLES)
            elapsed = np.maximum(0.0, time - self.took_effect - lags)
            commanded, _, _ = self.trajectory.sample_many(elapsed, self.start)
            errors = np.abs(q[None, :] - commanded)
            error = errors[int(np.argmin(errors.max(axis=1)))]
            over = np.flatnonzero(error > self.path_tolerance)
            if len(over):
                j = int(over[np.argmax(error[over] - self.path_tolerance[over])])
                self.status = ExecutionStatus(
                    ABORTED, f'joint {j} deviates {error[j]:.4f} from the commanded position, '
                    f'beyond the path tolerance {self.path_tolerance[j]:.4f}, at '
                    f'{time - self.took_effect:.3f} s', time, j)
            else:
                self.status = ExecutionStatus(EXECUTING, '', time)
            return self.status
        goal = self.trajectory.positions[-1]
        error = np.abs(q - goal)
        speed = np.abs(v)
        if np.all(error <= self.goal_tolerance) and \
                np.all(speed <= self.stopped_velocity_tolerance):
            self.status = ExecutionStatus(SUCCEEDED, f'at rest within the goal tolerance '
                                          f'{time - self.end:.3f} s after the end', time)
        elif self.goal_time_tolerance > 0.0 and time > self.end + self.goal_time_tolerance:
            far = error - self.goal_tolerance
            j = int(np.argmax(far)) if np.any(far > 0.0) else int(np.argmax(speed))
            self.status = ExecutionStatus(
                ABORTED, f'goal time missed: {time - self.end:.3f} s after the end, joint {j} '
                f'is {error[j]:.4f} from the goal (tolerance {self.goal_tolerance[j]:.4f}) '
                f'at {speed[j]:.4f}/s', time, j)
        else:
            self.status = ExecutionStatus(EXECUTING, '', time)
        return self.status

    def run(self, states: Iterable) -> ExecutionStatus:
        """Feed (time, positions, velocities) states until the execution ends; return the last."""
        for time, positions, velocities in states:
            if self.update(time, positions, velocities).done:
                break
        return self.status
