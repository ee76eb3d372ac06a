# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of execution.braking: stops within the limits, and plans continuing behind them."""

import numpy as np
import pytest

from conftest import PANDA_READY
from workspace_pf_planner.execution.braking import stop_point
from workspace_pf_planner.execution.commanded import CommandedMotion
from workspace_pf_planner.execution.interpolation import KinematicState, segment_state
from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.execution.timing import smooth_trajectory


@pytest.fixture(scope='module')
def moving(panda_model):
    """Return a smooth Panda motion, its limits, and its commanded states over time."""
    ready = np.array(PANDA_READY)
    path = np.array([ready, ready + [0.6, 0.3, -0.4, 0.5, 0.3, -0.3, 0.6],
                     ready + [1.0, -0.1, 0.2, 0.8, -0.2, 0.2, 1.0]])
    limits = JointLimits.from_parameters(panda_model.velocity_limits, 0.5, 2.0, 40.0)
    return smooth_trajectory(path, limits, lambda Q: -1), limits


def _brake(state, stop, step=1e-3):
    """Return t, q, v, a, jerk of the controller's quintic from ``state`` to the stop point."""
    t = np.linspace(0.0, stop.time, int(np.ceil(stop.time / step)) + 1)[:, None]
    zeros = np.zeros_like(state.positions)
    q, v, a = segment_state(state.positions, state.velocities, state.accelerations,
                            stop.state.positions, zeros, zeros, stop.time, t, 5)
    return t[:, 0], q, v, a, np.diff(a, axis=0) / (t[1, 0] - t[0, 0])


@pytest.mark.parametrize('fraction', [0.15, 0.4, 0.5, 0.8])
def test_stop_point_brakes_within_the_limits(moving, fraction):
    """Show the quintic to the stop point keeps every limit and ends at rest."""
    smooth, limits = moving
    state = smooth.trajectory.sample(fraction * smooth.duration, smooth.start)
    assert np.abs(state.velocities).max() > 0.1
    stop = stop_point(state, limits)
    _, q, v, a, jerk = _brake(state, stop)
    assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-6))
    assert np.all(np.abs(a) <= limits.acceleration * (1 + 1e-6))
    assert np.all(np.abs(jerk) <= limits.jerk * (1 + 1e-6))
    assert np.allclose(v[-1], 0.0) and np.allclose(a[-1], 0.0)
    assert np.allclose(q[-1], stop.state.positions)
    point = stop.trajectory
    assert point.times.tolist() == [stop.time] and point.degree == 5
    assert not point.velocities.any() and not point.accelerations.any()
    # Not much longer than the shortest brake the acceleration limit allows.
    shortest = float(np.max(np.abs(state.velocities) / limits.acceleration))
    assert shortest < stop.time < 3.0 * shortest + 0.1


def test_stop_from_constant_velocity_is_along_the_motion(panda_model):
    """Show an arm at constant velocity stops on the line of its motion, at v T / 2."""
    limits = JointLimits.from_parameters(panda_model.velocity_limits, 0.5, 2.0, 40.0)
    v0 = np.array([0.8, -0.5, 0.3, 0.9, 0.0, -0.2, 1.0])
    state = KinematicState(np.array(PANDA_READY), v0, np.zeros(7))
    stop = stop_point(state, limits)
    assert np.allclose(stop.state.positions - state.positions, v0 * stop.time / 2.0)
    assert stop.time >= 1.5 * np.max(np.abs(v0) / limits.acceleration) - 1e-9
    _, q, v, _, _ = _brake(state, stop)
    # The speed falls monotonically: it never turns back.
    assert np.all(np.diff(np.abs(v[:, 6])) <= 1e-9)
    Q = CommandedMotion(stop.trajectory, state, 0.0).samples_from(0.0, 0.005)
    assert np.abs(np.diff(Q, axis=0)).max() <= 0.005 + 1e-12
    assert np.allclose(Q[0], state.positions) and np.allclose(Q[-1], stop.state.positions)


def test_stop_of_an_arm_at_rest_holds_it(panda_model):
    """Show an arm at rest is held where it is, at a point in the future."""
    limits = JointLimits.from_parameters(panda_model.velocity_limits, 0.5, 2.0, 40.0)
    stop = stop_point(KinematicState.at_rest(PANDA_READY), limits, min_duration=0.1)
    assert np.allclose(stop.state.positions, PANDA_READY) and stop.time == pytest.approx(0.1)


def test_commanded_state_is_the_trajectory_at_the_elapsed_time(moving):
    """Show the state when a message takes effect is the trajectory's at that elapsed time."""
    smooth, _ = moving
    motion = CommandedMotion(smooth.trajectory, smooth.start, 100.0)
    state = motion.state_at(101.25)
    expected = smooth.trajectory.sample(1.25, smooth.start)
    assert np.allclose(state.positions, expected.positions)
    assert np.allclose(state.velocities, expected.velocities)
    assert np.allclose(motion.state_at(99.0).positions, smooth.start.positions)
