# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of execution.monitor on real sampled trajectories."""

import numpy as np
import pytest

from conftest import PANDA_READY
from workspace_pf_planner.exceptions import ParameterError
from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.execution.monitor import (
    ABORTED, EXECUTING, ExecutionMonitor, SUCCEEDED)
from workspace_pf_planner.execution.timing import smooth_trajectory

RATE = 100.0  # [Hz] of the measured joint states
TOOK_EFFECT = 50.0  # [s] on the measurement clock


@pytest.fixture(scope='module')
def smooth(panda_model):
    """Return a smooth Panda trajectory through three waypoints."""
    ready = np.array(PANDA_READY)
    path = np.array([ready, ready + [0.5, 0.2, -0.3, 0.4, 0.2, -0.2, 0.5],
                     ready + [0.9, -0.1, 0.1, 0.7, -0.1, 0.1, 0.8]])
    limits = JointLimits.from_parameters(panda_model.velocity_limits, 0.5, 2.0, 40.0)
    return smooth_trajectory(path, limits, lambda Q: -1)


def _measured(smooth, lag=0.01, extra=1.0):
    """Yield (time, q, v) of an arm that follows the command ``lag`` seconds late."""
    for t in np.arange(0.0, smooth.duration + extra, 1.0 / RATE):
        state = smooth.trajectory.sample(max(0.0, t - lag), smooth.start)
        yield TOOK_EFFECT + t, state.positions, state.velocities


def _monitor(smooth, **changes):
    settings = dict(path_tolerance=0.05, goal_tolerance=0.005, goal_time_tolerance=0.5)
    settings.update(changes)
    return ExecutionMonitor(smooth.trajectory, smooth.start, TOOK_EFFECT, **settings)


def test_following_arm_succeeds_after_the_end(smooth):
    """Show a lagging but faithful arm executes, then succeeds at rest after the end."""
    monitor = _monitor(smooth)
    states = list(_measured(smooth))
    middle = states[len(states) // 3]
    assert monitor.update(*middle).state == EXECUTING
    status = monitor.run(states[len(states) // 3 + 1:])
    assert status.state == SUCCEEDED
    assert TOOK_EFFECT + smooth.duration <= status.time < TOOK_EFFECT + smooth.duration + 0.1


def test_deviation_beyond_path_tolerance_aborts_with_joint_and_time(smooth):
    """Show a joint pushed off its command aborts at the first state past the tolerance."""
    monitor = _monitor(smooth, path_tolerance=[0.05, 0.05, 0.02, 0.05, 0.05, 0.05, 0.05])

    def pushed():
        for t, q, v in _measured(smooth):
            q = q.copy()
            if t >= TOOK_EFFECT + 1.0:
                q[2] += 0.03
            yield t, q, v

    status = monitor.run(pushed())
    assert status.state == ABORTED and status.joint == 2
    assert status.time == pytest.approx(TOOK_EFFECT + 1.0, abs=1.0 / RATE)
    assert 'path tolerance' in status.reason
    # Final states stick.
    assert monitor.update(TOOK_EFFECT + 2.0, smooth.start.positions,
                          np.zeros(7)).state == ABORTED


def test_arm_that_stops_short_misses_the_goal_time(smooth):
    """Show an arm that halts before the goal aborts once the goal time tolerance passes."""
    monitor = _monitor(smooth, path_tolerance=10.0)
    halt = TOOK_EFFECT + 0.9 * smooth.duration

    def stalled():
        held = None
        for t, q, v in _measured(smooth, extra=2.0):
            if t >= halt:
                held = q if held is None else held
                q, v = held, np.zeros_like(v)
            yield t, q, v

    status = monitor.run(stalled())
    assert status.state == ABORTED and 'goal time missed' in status.reason
    end = TOOK_EFFECT + smooth.duration
    assert end + 0.5 < status.time <= end + 0.5 + 1.5 / RATE


def test_moving_arm_at_the_goal_has_not_succeeded(smooth):
    """Show being at the goal while faster than the stopped tolerance is not success."""
    monitor = _monitor(smooth, goal_time_tolerance=0.0)
    goal = smooth.trajectory.positions[-1]
    end = TOOK_EFFECT + smooth.duration
    assert monitor.update(end + 5.0, goal, np.full(7, 0.02)).state == EXECUTING
    assert monitor.update(end + 5.1, goal, np.full(7, 0.005)).state == SUCCEEDED


def test_wrong_tolerance_count_is_refused(smooth):
    """Show a path tolerance of the wrong count fails."""
    with pytest.raises(ParameterError):
        _monitor(smooth, path_tolerance=[0.1, 0.1])
