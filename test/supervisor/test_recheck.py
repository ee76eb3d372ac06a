# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The re-check of a published trajectory and the one verdict of what to publish."""

import numpy as np

from workspace_pf_planner.geometry import Obstacle, pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.supervisor.goal_state import GoalState
from workspace_pf_planner.supervisor.goals import Goal, Refusal
from workspace_pf_planner.supervisor.recheck import (decide, first_look, obstacles_fingerprint,
                                                     Published, remaining_path,
                                                     RemainderCheck, Verdict)

# The two-link arm swings joint1 from 0 to pi/2: its tip sweeps from (2, 0) to (0, 2).
TIMES = np.array([0.0, 1.0, 2.0])
POSITIONS = np.array([[0.0, 0.0], [np.pi / 4, 0.0], [np.pi / 2, 0.0]])


def _published(model, fingerprint=0):
    goal = Goal(7, {}, {}, (), PlannerParameters(), model, 1, 1)
    return Published(goal, model, TIMES, POSITIONS, 100.0, fingerprint)


def test_remaining_path_starts_at_the_interpolated_now():
    """Show the rest of a trajectory begins where the robot is now, then its later points."""
    rest = remaining_path(TIMES, POSITIONS, 0.5)
    np.testing.assert_allclose(rest, [[np.pi / 8, 0.0], POSITIONS[1], POSITIONS[2]])
    np.testing.assert_allclose(remaining_path(TIMES, POSITIONS, -1.0), POSITIONS)
    np.testing.assert_allclose(remaining_path(TIMES, POSITIONS, 5.0), POSITIONS[-1:])


def test_fingerprint_tells_obstacles_apart_by_shape_and_pose():
    """Show equal obstacles give equal fingerprints, a moved or resized one another."""
    ball = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.0, 0.0)), radius=0.1)
    same = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.0, 0.0)), radius=0.1)
    moved = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.1, 0.0)), radius=0.1)
    bigger = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.0, 0.0)), radius=0.2)
    assert obstacles_fingerprint([ball]) == obstacles_fingerprint([same])
    assert len({obstacles_fingerprint(o) for o in ([ball], [moved], [bigger], [])}) == 4


def test_first_look_needs_no_check_when_finished_or_unchanged(two_link_model):
    """Show a run-out trajectory is finished and unchanged obstacles need no check."""
    published = _published(two_link_model, fingerprint=42)
    assert first_look(published, 42, 2.5) is Verdict.FINISHED
    assert first_look(published, 42, 1.0) is Verdict.UNCHANGED
    assert first_look(published, 43, 1.0) is None


def test_remainder_check_sees_an_obstacle_ahead_but_not_one_behind(two_link_model):
    """Show an obstacle on the rest of the sweep blocks it; one on the part done does not."""
    check = RemainderCheck()
    published = _published(two_link_model)
    ahead = [Obstacle('ahead', 'sphere', pose_matrix((0.0, 2.0, 0.0)), radius=0.2)]
    behind = [Obstacle('behind', 'sphere', pose_matrix((2.0, 0.0, 0.0)), radius=0.2)]
    warnings = []
    assert not check.check(published, ahead, 1.0, warnings.append)
    assert check.check(published, behind, 1.0, warnings.append)
    assert check.check(published, [], 1.0, warnings.append) and warnings == []


def test_decide_keeps_going_replans_or_stops(two_link_model):
    """Show the verdicts: clear, superseded, replan (blocked status), stop (stopped status)."""
    published = _published(two_link_model)
    assert decide(published, True, False, None, 1.0) == (Verdict.CLEAR, None, '', '')
    assert decide(published, False, True, None, 1.0).verdict is Verdict.SUPERSEDED
    assert decide(published, False, True, None, 1.0).state is None
    replan = decide(published, False, False, None, 1.0)
    assert (replan.verdict, replan.state, replan.status) == (
        Verdict.REPLAN, GoalState.BLOCKED, 'obstacles_changed')
    assert 'at 1.00 s of 2.00 s' in replan.message and replan.message.startswith('goal 7:')
    stop = decide(published, False, False, Refusal('stale_joint_state', 'too old'), 1.0)
    assert (stop.verdict, stop.state, stop.status) == (
        Verdict.STOP, GoalState.STOPPED, 'stale_joint_state')
    assert 'cannot be replanned: too old' in stop.message and 'empty trajectory' in stop.message
