# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Named goals from the SRDF and pose goals in a frame, converted without rclpy."""

import os

import numpy as np
import pytest

from conftest import PANDA_ARM_JOINTS, PANDA_SHARE
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.planning.pose_goal import quaternion_matrix
from workspace_pf_planner.supervisor.pose_goals import (named_goal_positions,
                                                        parse_group_states,
                                                        pose_goal_in_planning_frame)

PANDA_SRDF = os.path.join(PANDA_SHARE, 'example-robot-data', 'robots', 'panda_description',
                          'srdf', 'panda.srdf')


def panda_states():
    """Return the Panda SRDF's group states."""
    with open(PANDA_SRDF, encoding='utf-8') as stream:
        return parse_group_states(stream.read())


def test_panda_srdf_group_state_gives_the_planned_joints():
    """Show the Panda's 'default' state names all seven arm joints, fingers left out."""
    positions = named_goal_positions(panda_states(), 'default', PANDA_ARM_JOINTS)
    assert list(positions) == list(PANDA_ARM_JOINTS)
    assert positions['panda_joint4'] == pytest.approx(-2.35619)


def test_unknown_name_is_refused_with_the_known_list():
    """Show an unknown name's refusal lists the SRDF's names."""
    with pytest.raises(InputError, match=r"unknown named goal 'home'; known: default"):
        named_goal_positions(panda_states(), 'home', PANDA_ARM_JOINTS)
    with pytest.raises(InputError, match='no SRDF'):
        named_goal_positions({}, 'home', PANDA_ARM_JOINTS)


def test_state_missing_a_planned_joint_is_refused():
    """Show a group state that lacks a planned joint is refused, naming it."""
    states = parse_group_states('<robot name="r"><group_state name="up" group="arm">'
                                '<joint name="a" value="0.5"/></group_state></robot>')
    assert states == {'up': {'a': 0.5}}
    with pytest.raises(InputError, match=r"\['b'\]"):
        named_goal_positions(states, 'up', ['a', 'b'])


def test_pose_in_a_link_frame_is_moved_to_the_planning_frame():
    """Show a pose given in a link frame is composed with that link's pose."""
    T_link = np.eye(4)
    T_link[:3, :3] = quaternion_matrix((0.0, 0.0, np.sin(0.25), np.cos(0.25)))
    T_link[:3, 3] = (0.1, 0.2, 0.3)

    def resolve(frame):
        if frame != 'link':
            raise InputError(f'unknown frame {frame!r}')
        return T_link

    goal = pose_goal_in_planning_frame('link', (0.1, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), resolve,
                                       None, 1e-3, 0.01)
    np.testing.assert_allclose(goal.position, T_link[:3, :3] @ [0.1, 0.0, 0.0] + T_link[:3, 3])
    np.testing.assert_allclose(goal.rotation, T_link[:3, :3], atol=1e-12)
    same = pose_goal_in_planning_frame('', (0.5, 0.0, 0.2), (0.0, 0.0, 0.0, 1.0), resolve,
                                       'tool', 1e-3, 0.01)
    assert same.position == (0.5, 0.0, 0.2) and same.link == 'tool'
    with pytest.raises(InputError, match='unknown frame'):
        pose_goal_in_planning_frame('elsewhere', (0, 0, 0), (0, 0, 0, 1), resolve, None, 1e-3,
                                    0.01)
    with pytest.raises(InputError, match='no joint state'):
        pose_goal_in_planning_frame('link', (0, 0, 0), (0, 0, 0, 1), lambda frame: None, None,
                                    1e-3, 0.01)
