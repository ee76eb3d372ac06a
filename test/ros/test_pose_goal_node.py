# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's ~/pose_goal and ~/named_goal on an in-process PlannerNode with the Panda."""

import os
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
import rclpy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from conftest import config_path, PANDA_READY, PANDA_SHARE, PANDA_URDF
from planning.support import PANDA_GOAL
from robustness_support import InProcessNode, init_context
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.pose_goal import matrix_quaternion
from workspace_pf_planner.model.robot_model import RobotModel

# A node in process with the Panda: seconds per test.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]
PANDA_SRDF = os.path.join(PANDA_SHARE, 'example-robot-data', 'robots', 'panda_description',
                          'srdf', 'panda.srdf')
TOOL = 'panda_hand_tcp'


@pytest.fixture(scope='module')
def panda_node():
    """An in-process PlannerNode with the Panda, its SRDF and a joint state at PANDA_READY."""
    context = init_context()
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    node = InProcessNode(context, urdf_path=PANDA_URDF, srdf_path=PANDA_SRDF,
                         package_paths=[PANDA_SHARE],
                         planned_joints=list(params.planned_joints),
                         attractive_links=list(params.attractive_links),
                         attractive_offsets=list(params.attractive_offsets),
                         joint_attraction_gain=params.joint_attraction_gain,
                         joint_state_timeout=0.0)
    names = [f'panda_joint{i}' for i in range(1, 8)]
    deadline = time.monotonic() + 120.0
    while node.node._model is None and time.monotonic() < deadline:
        time.sleep(0.05)
    node.node._on_joint_state(JointState(name=names, position=list(PANDA_READY)))
    yield node
    node.destroy()
    rclpy.try_shutdown(context=context)


def next_seq(node):
    """Return the sequence number the next goal gets."""
    with node.node._lock:
        return node.node._goal_seq + 1


def test_pose_goal_is_reached_and_reports_its_errors(panda_node):
    """Show a PoseStamped in the planning frame is planned and reported with its errors."""
    model = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE],
                                      planned_joints=[f'panda_joint{i}' for i in range(1, 8)])
    T = model.link_pose_array(np.array(PANDA_GOAL))[model.link_index(TOOL)]
    msg = PoseStamped()
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = T[:3, 3]
    o = matrix_quaternion(T[:3, :3])
    msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z, \
        msg.pose.orientation.w = o
    seq = next_seq(panda_node)
    panda_node.node._on_pose_goal(msg)
    state, values, message = panda_node.final(seq, timeout=120.0)
    assert state == 'reached', message
    assert float(values['goal_position_error']) <= 1e-3
    assert float(values['goal_orientation_error']) <= 0.01
    assert panda_node.trajectory.messages, 'no trajectory published'


def test_pose_goal_in_an_unknown_frame_is_refused(panda_node):
    """Show a pose in a frame that is neither the planning frame nor a link is refused."""
    msg = PoseStamped()
    msg.header.frame_id = 'somewhere'
    msg.pose.orientation.w = 1.0
    seq = next_seq(panda_node)
    panda_node.node._on_pose_goal(msg)
    state, _, message = panda_node.final(seq)
    assert state == 'rejected' and 'somewhere' in message


def test_unknown_named_goal_lists_the_known_ones(panda_node):
    """Show an unknown named goal is refused with the SRDF's names."""
    seq = next_seq(panda_node)
    panda_node.node._on_named_goal(String(data='home'))
    state, _, message = panda_node.final(seq)
    assert state == 'rejected'
    assert "unknown named goal 'home'; known: default" in message


def test_named_goal_plans_to_the_group_state(panda_node):
    """Show the SRDF's 'default' state is planned as a joint goal and reached."""
    seq = next_seq(panda_node)
    panda_node.node._on_named_goal(String(data='default'))
    state, _, message = panda_node.final(seq, timeout=120.0)
    assert state == 'reached', message
    last = panda_node.trajectory.messages[-1].points[-1].positions
    np.testing.assert_allclose(last, [0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398],
                               atol=0.011)
