# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A pose goal's frame and reach as the node takes them (supervisor.pose_goals), the Panda's."""

import numpy as np
import pytest

from conftest import PANDA_ARM_JOINTS, PANDA_READY, PANDA_SHARE, PANDA_URDF
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.planning.pose_goal import PoseGoal
from workspace_pf_planner.supervisor.pose_goals import (frames_at, planning_model,
                                                        pose_goal_in_planning_frame,
                                                        reach_problem)

TOOL = 'panda_hand_tcp'


@pytest.fixture(scope='module')
def model():
    """The Panda planning its arm joints; the fingers held."""
    return RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE], planned_joints=PANDA_ARM_JOINTS)


def state(**others):
    """Return joint positions at PANDA_READY, with ``others`` (a finger) beside them."""
    return {**dict(zip(PANDA_ARM_JOINTS, PANDA_READY)), **others}


def test_pose_beyond_the_reach_is_told_with_its_distance(model):
    """Show a pose 3 m out is beyond the reach, said with the tool, distance and bound."""
    problem = reach_problem(model, state(panda_finger_joint1=0.02), PoseGoal((3.0, 0.0, 0.5)),
                            TOOL)
    assert problem is not None and 'outside the arm\'s reach' in problem
    assert TOOL in problem and '3.005 m' in problem


def test_reachable_pose_and_undecidable_cases_pass(model):
    """Show a pose at the tool's own place passes, as do an unknown link and a partial state."""
    T = model.link_pose_array(np.array(PANDA_READY))[model.link_index(TOOL)]
    assert reach_problem(model, state(), PoseGoal(tuple(T[:3, 3])), TOOL) is None
    far = PoseGoal((3.0, 0.0, 0.5))
    assert reach_problem(model, state(), far, None) is None
    assert reach_problem(model, state(), PoseGoal((3.0, 0.0, 0.5), link='nope'), TOOL) is None
    partial = {'panda_joint1': 0.0}
    assert reach_problem(model, partial, far, TOOL) is None


def test_link_frame_resolves_without_the_fingers_state():
    """Show a pose in the tool's frame is placed at the arm's state, fingers unreported.

    The node's robot moves the fingers too; the plan holds them, and so does the frame.
    """
    full = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE])
    assert 'panda_finger_joint1' in full.joint_names
    model = planning_model(full, PANDA_ARM_JOINTS, state())
    assert tuple(model.joint_names) == PANDA_ARM_JOINTS
    resolve = frames_at(model, state())
    T_tool = full.link_pose_array(np.array(PANDA_READY + (0.0,)))[full.link_index(TOOL)]
    np.testing.assert_allclose(resolve(TOOL), T_tool, atol=1e-12)
    np.testing.assert_allclose(resolve('panda_link0'), np.eye(4))
    goal = pose_goal_in_planning_frame(TOOL, (0.0, 0.0, 0.05), (0.0, 0.0, 0.0, 1.0), resolve,
                                       None, 1e-3, 0.01)
    np.testing.assert_allclose(goal.position, T_tool[:3, 3] + 0.05 * T_tool[:3, 2],
                               atol=1e-12)
    with pytest.raises(InputError, match='neither the planning frame'):
        resolve('camera')
    assert frames_at(model, {'panda_joint1': 0.0})(TOOL) is None
