# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Joint states, goals, trajectories and statuses to and from messages, without rclpy.init."""

import numpy as np
import pytest
from ros_test_support import reached_plan
from sensor_msgs.msg import JointState

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.ros import conversions as conv


@pytest.fixture(scope='module')
def reached(two_link_model):
    """A reached plan of the two-link arm around one ball."""
    return reached_plan(two_link_model)


def test_joint_state_merging_and_refusals():
    """Show partial JointStates merge by name and malformed ones are refused whole."""
    state = conv.merge_joint_state({}, JointState(name=['a', 'b'], position=[1.0, 2.0]))
    state = conv.merge_joint_state(state, JointState(name=['b', 'c'], position=[3.0, 4.0]))
    assert state == {'a': 1.0, 'b': 3.0, 'c': 4.0}
    for bad, words in ((JointState(name=['a', 'b'], position=[1.0]), 'names but'),
                       (JointState(name=['a'], position=[float('nan')]), 'non-finite'),
                       (JointState(name=['a'], position=[float('inf')]), 'non-finite'),
                       (JointState(name=['a', 'a'], position=[1.0, 2.0]), 'more than once'),
                       (JointState(name=[''], position=[1.0]), 'empty')):
        with pytest.raises(InputError, match=words):
            conv.merge_joint_state(state, bad)


def test_goal_configuration_checks_names(two_link_model):
    """Show goals are ordered by the planned joints and unknown or missing names refused."""
    q = conv.goal_configuration({'joint2': -0.5, 'joint1': 1.0}, two_link_model.joint_names)
    np.testing.assert_array_equal(q, [1.0, -0.5])
    with pytest.raises(InputError, match='unknown joints'):
        conv.goal_configuration({'joint1': 1.0, 'joint2': 0.0, 'elbow': 0.1},
                                two_link_model.joint_names)
    with pytest.raises(InputError, match='no position'):
        conv.goal_configuration({'joint1': 1.0}, two_link_model.joint_names)


def test_trajectory_to_msg(reached):
    """Show the JointTrajectory: names, stamp 0, increasing times, velocities, accelerations."""
    _, _, result = reached
    trajectory = result.trajectory
    msg = conv.trajectory_to_msg(trajectory, result.joint_names, frame_id='base_link')
    assert list(msg.joint_names) == ['joint1', 'joint2']
    assert msg.header.frame_id == 'base_link'
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 0)
    assert len(msg.points) == len(trajectory.times)
    np.testing.assert_allclose(msg.points[-1].positions, trajectory.positions[-1])
    times = [conv.duration_to_seconds(p.time_from_start) for p in msg.points]
    assert times[0] > 0.0 and all(b > a for a, b in zip(times, times[1:]))
    np.testing.assert_allclose(times, trajectory.times, atol=1e-9)
    for point, v, a in zip(msg.points, trajectory.velocities, trajectory.accelerations):
        np.testing.assert_allclose(point.velocities, v)
        np.testing.assert_allclose(point.accelerations, a)
    back = conv.msg_to_trajectory(msg)
    assert back.degree == 5
    np.testing.assert_allclose(back.positions, trajectory.positions)


def test_trajectory_times_must_increase(reached):
    """Show a trajectory whose times repeat after rounding is refused, and one of no points."""
    _, _, result = reached
    from dataclasses import replace
    trajectory = result.trajectory
    repeated = replace(trajectory, times=np.concatenate(([trajectory.times[0]],
                                                         trajectory.times[:-1])))
    with pytest.raises(InputError, match='strictly increasing'):
        conv.trajectory_to_msg(repeated, result.joint_names)
    with pytest.raises(InputError, match='no points'):
        conv.msg_to_trajectory(conv.trajectory_to_msg(trajectory, result.joint_names).__class__())


def test_status_message(reached):
    """Show the DiagnosticStatus levels and values for reached, failed and rejected goals."""
    _, _, result = reached
    msg = conv.status_to_msg('reached', 3, name='/planner', hardware_id='two_link',
                             status='reached', message=result.message, result=result)
    values = conv.status_values(msg)
    assert msg.level == conv.LEVEL_OK and msg.name == '/planner'
    assert msg.hardware_id == 'two_link'
    assert values['state'] == 'reached' and values['goal_id'] == '3'
    assert int(values['iterations']) == result.iterations
    assert float(values['planning_time']) == pytest.approx(result.planning_time, abs=1e-6)
    assert float(values['min_clearance']) == pytest.approx(result.min_clearance, abs=1e-6)
    assert conv.status_to_msg('failed', 1, name='n', hardware_id='').level == conv.LEVEL_WARN
    rejected = conv.status_to_msg('rejected', 1, name='n', hardware_id='',
                                  status='invalid_input', message='why')
    assert rejected.level == conv.LEVEL_ERROR and rejected.message == 'why'
    assert conv.status_values(rejected)['status'] == 'invalid_input'
