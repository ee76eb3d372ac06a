# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A goal's admission, pre-emption and final words, decided without rclpy."""

from dataclasses import replace
import math

import numpy as np
import pytest

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.execution.timing import smooth_trajectory
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.pose_goal import PoseGoal
from workspace_pf_planner.planning.result import PlanResult
from workspace_pf_planner.supervisor import goals
from workspace_pf_planner.supervisor.goal_state import FINAL_STATES, GoalState
from workspace_pf_planner.supervisor.goals import Goal


def _goal(model, seq=3, replan=False, description_version=1):
    return Goal(seq, {'joint1': 1.0, 'joint2': 0.5}, {'joint1': 0.0, 'joint2': 0.1}, (),
                PlannerParameters(), model, 1, description_version, replan=replan)


def test_goal_states_are_the_status_words():
    """Show each state is the very string ~/status says, and equal to it."""
    assert [str(s) for s in GoalState] == [
        'accepted', 'planning', 'replanning', 'reached', 'failed', 'rejected', 'preempted',
        'blocked', 'stopped', 'executing', 'succeeded', 'aborted']
    assert GoalState.REACHED == 'reached' and f'{GoalState.STOPPED}' == 'stopped'
    assert GoalState.PLANNING not in FINAL_STATES and GoalState.STOPPED in FINAL_STATES


def test_refusal_names_the_missing_model_state_or_freshness(two_link_model):
    """Show a goal is refused without a model, without a state, or with a stale state."""
    state = {'joint1': 0.0}
    assert goals.refusal(None, 'no urdf', state, 0.0, 1.0, '/joint_states') == \
        ('no_robot_model', 'no urdf')
    empty = goals.refusal(two_link_model, '', {}, 0.0, 1.0, '/joint_states')
    assert empty.status == 'no_joint_state' and '/joint_states' in empty.message
    stale = goals.refusal(two_link_model, '', state, 1.5, 1.0, '/joint_states')
    assert stale.status == 'stale_joint_state' and '1.50 s old' in stale.message
    assert goals.refusal(two_link_model, '', state, 1.5, 0.0, '/joint_states') is None
    assert goals.refusal(two_link_model, '', state, 0.5, 1.0, '/joint_states') is None


def test_announcements_of_admission_and_planning(two_link_model):
    """Show the accepted, superseded, planning and replanning words."""
    goal = _goal(two_link_model)
    assert goals.accepted(goal) == (GoalState.ACCEPTED, 'accepted',
                                    'goal 3 accepted: 2 joints, 0 obstacles')
    pose = goal._replace(positions={}, pose=PoseGoal((0.5, 0.0, 0.0), link='tool_link'))
    assert goals.accepted(pose).message == 'goal 3 accepted: a pose of tool_link, 0 obstacles'
    assert goals.superseded(None, 4) is None and goals.superseded(goal, 3) is None
    assert goals.superseded(goal, 4) == (GoalState.PREEMPTED, 'preempted',
                                         'superseded by goal 4 before planning started')
    assert goals.planning(goal).state == GoalState.PLANNING
    again = goals.planning(goal._replace(replan=True))
    assert again.state == GoalState.REPLANNING and again.status == 'obstacles_changed'


def test_a_plan_is_moot_after_a_newer_goal_a_new_robot_or_shutdown(two_link_model):
    """Show what makes a running plan moot, and the reason given for each."""
    goal = _goal(two_link_model)
    assert not goals.plan_is_moot(goal, False, 3, 1)
    assert goals.plan_is_moot(goal, True, 3, 1)
    assert goals.moot_reason(goal, True, 3, 1) == 'the node is shutting down'
    assert goals.plan_is_moot(goal, False, 3, 2)
    assert goals.moot_reason(goal, False, 3, 2) == 'abandoned: a new robot description arrived'
    assert goals.plan_is_moot(goal, False, 5, 1)
    assert goals.moot_reason(goal, False, 5, 1) == 'pre-empted by goal 5'


def test_start_configuration_orders_and_requires_the_planned_joints(two_link_model):
    """Show the start follows the planned joints' order; a missing joint is refused."""
    goal = _goal(two_link_model)
    np.testing.assert_array_equal(goals.start_configuration(goal, ['joint2', 'joint1']),
                                  [0.1, 0.0])
    with pytest.raises(InputError, match='no position for planned joints'):
        goals.start_configuration(goal, ['joint1', 'joint3'])


@pytest.fixture
def result():
    """A reached PlanResult with a two-point trajectory of the two-link arm."""
    path = np.array([[0.0, 0.0], [0.2, 0.1]])
    trajectory = smooth_trajectory(path, JointLimits([1.0, 1.0], [1.0, 1.0], [10.0, 10.0]),
                                   lambda Q: -1).trajectory
    return PlanResult('reached', 'straight joint-space motion', ('joint1', 'joint2'), path,
                      iterations=0, planning_time=0.01, min_clearance=0.25,
                      trajectory=trajectory)


def test_an_unreached_replan_stops_and_an_unreached_plan_fails(two_link_model, result):
    """Show a failed replan says stopped (the arm rests where braked), a first plan failed."""
    failed = replace(result, status='local_minimum', message='stuck')
    first = goals.unreached(_goal(two_link_model), failed)
    assert first.announcement == (GoalState.FAILED, 'local_minimum', 'stuck')
    assert first.log == 'goal 3: local_minimum: stuck'
    replan = goals.unreached(_goal(two_link_model, replan=True), failed)
    assert replan.announcement.state == GoalState.STOPPED
    assert 'no new plan was found (local_minimum: stuck)' in replan.log
    assert replan.log == replan.announcement.message


def test_reached_words_and_values(two_link_model, result):
    """Show the reached status carries the trajectory stamp and marks replans."""
    announcement, extra = goals.reached(_goal(two_link_model), result, (12, 5), 3.25)
    assert announcement == (GoalState.REACHED, 'reached', 'straight joint-space motion')
    assert extra == {'trajectory_stamp': '12.000000005', 'published_at': '3.250000000'}
    announcement, extra = goals.reached(_goal(two_link_model, replan=True), result, (1, 0),
                                        1.0)
    assert announcement.message.startswith('replanned around the changed obstacles: ')
    assert extra['replanned'] == 'true'
    summary = goals.reached_summary(_goal(two_link_model, replan=True), result)
    assert summary.startswith('goal 3: reached (replanned); planning 10.0 ms')
    assert 'min clearance 0.250 m' in summary and math.isfinite(result.min_clearance)
