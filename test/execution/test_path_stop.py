# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of execution.braking.path_stop: a commanded motion stopped on its own path."""

import numpy as np
import pytest

from conftest import PANDA_READY
from workspace_pf_planner.execution.braking import path_stop, stop_point
from workspace_pf_planner.execution.commanded import CommandedMotion
from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.execution.timing import smooth_trajectory
from workspace_pf_planner.supervisor.execution import controller_start, PUBLISH_WINDOW


@pytest.fixture(scope='module')
def curved(panda_model):
    """Return a Panda motion whose path turns at its waypoints, and its limits."""
    ready = np.array(PANDA_READY)
    path = np.array([ready, ready + [0.8, 0.3, -0.4, 0.5, 0.3, -0.3, 0.6],
                     ready + [0.2, -0.4, 0.5, 0.9, -0.5, 0.4, 1.2],
                     ready + [1.1, -0.1, 0.2, 0.3, -0.2, 0.2, 0.2]])
    limits = JointLimits.from_parameters(panda_model.velocity_limits, 0.5, 2.0, 40.0)
    smooth = smooth_trajectory(path, limits, lambda Q: -1)
    return CommandedMotion(smooth.trajectory, smooth.start, 0.0), limits


def _executed(stop, start, step=1e-3):
    """Return t, q, v, a of the controller running the stop from ``start``."""
    t = np.arange(0.0, stop.time + step, step)
    q, v, a = stop.trajectory.sample_many(t, start)
    return t, q, v, a


def _off_path(motion, Q):
    """Return the largest joint-space distance of configurations Q from the motion's path."""
    path = motion.samples_from(0.0, 1e-3)
    return max(float(np.min(np.max(np.abs(path - q), axis=1))) for q in Q)


@pytest.mark.parametrize('fraction', [0.2, 0.35, 0.5, 0.65, 0.8])
def test_path_stop_stays_on_the_path_where_the_straight_stop_leaves_it(curved, fraction):
    """Show the stop keeps to the motion's path and its velocity limits, and comes to rest."""
    motion, limits = curved
    now = fraction * motion.trajectory.duration
    start = controller_start(motion, motion.trajectory.positions[-1], now)
    assert np.abs(start.velocities).max() > 0.2
    stop = path_stop(motion, start, now, limits)
    t, q, v, a = _executed(stop, start)
    assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-6))
    assert np.allclose(q[-1], stop.state.positions) and np.allclose(v[-1], 0.0)
    trajectory = stop.trajectory
    assert trajectory.degree == 5 and np.all(np.diff(trajectory.times) > 0.0)
    assert trajectory.times[0] > 0.0
    assert not trajectory.velocities[-1].any() and not trajectory.accelerations[-1].any()
    # Past the controller's first segment, the limits hold to within the path stop's share.
    later = t >= trajectory.times[0]
    jerk = np.diff(a[later], axis=0) / np.diff(t[later])[:, None]
    assert np.all(np.abs(a[later]) <= 1.1 * limits.acceleration * (1 + 1e-3))
    assert np.all(np.abs(jerk) <= 1.1 * limits.jerk * (1 + 1e-3))
    straight = stop_point(start, limits)
    _, q_straight, _, _ = _executed(straight, start)
    on_path, off_path = _off_path(motion, q[::5]), _off_path(motion, q_straight[::5])
    assert on_path <= 2e-3 and on_path <= 0.1 * off_path
    assert stop.time <= 2.5 * straight.time


def test_a_path_stop_taken_late_keeps_the_velocity_limits(curved):
    """Show a stop the controller takes a publish window late still brakes within them."""
    motion, limits = curved
    for fraction in (0.2, 0.5, 0.8):
        now = fraction * motion.trajectory.duration
        stop = path_stop(motion, controller_start(motion, motion.trajectory.positions[-1], now),
                         now, limits)
        taken = controller_start(motion, motion.trajectory.positions[-1],
                                 now + PUBLISH_WINDOW)
        _, _, v, _ = _executed(stop, taken)
        assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-3))


@pytest.mark.parametrize('left', [0.03, 0.15])
def test_a_motion_about_to_end_stops_on_its_path_by_its_end(curved, left):
    """Show a motion near its end stops on its path, at its last point at the farthest."""
    motion, limits = curved
    now = motion.trajectory.duration - left
    start = controller_start(motion, motion.trajectory.positions[-1], now)
    stop = path_stop(motion, start, now, limits)
    _, q, v, _ = _executed(stop, start)
    # The path advances by half the braking time: never past its end.
    assert stop.time <= max(2.0 * left, 0.05) + 1e-9  # 0.05 s: the shortest brake
    assert _off_path(motion, q[::5]) <= 1e-4
    assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-6))
