# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The re-check of a published trajectory and the one verdict of what to publish."""

import numpy as np

from workspace_pf_planner.execution.commanded import CommandedMotion
from workspace_pf_planner.execution.interpolation import KinematicState, PointTrajectory
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.supervisor.goal_state import GoalState
from workspace_pf_planner.supervisor.goals import Goal, Refusal
from workspace_pf_planner.supervisor.recheck import (checked_against, decide, first_look,
                                                     obstacles_fingerprint, Published,
                                                     RemainderCheck, unchecked, Verdict)

# The two-link arm swings joint1 from 0 to pi/2 in 2 s, published at t = 100 s: its tip
# sweeps from (2, 0) to (0, 2).
TOOK_EFFECT = 100.0
MOTION = CommandedMotion(PointTrajectory(np.array([1.0, 2.0]),
                                         np.array([[np.pi / 4, 0.0], [np.pi / 2, 0.0]])),
                         KinematicState.at_rest([0.0, 0.0]), TOOK_EFFECT)


def _published(model, fingerprint=0):
    goal = Goal(7, {}, {}, (), PlannerParameters(), model, 1, 1)
    return Published(goal, model, MOTION, fingerprint)


def test_fingerprint_tells_obstacles_apart_by_shape_and_pose():
    """Show equal obstacles give equal fingerprints, a moved or resized one another."""
    ball = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.0, 0.0)), radius=0.1)
    same = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.0, 0.0)), radius=0.1)
    moved = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.1, 0.0)), radius=0.1)
    bigger = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.0, 0.0)), radius=0.2)
    assert obstacles_fingerprint([ball]) == obstacles_fingerprint([same])
    assert len({obstacles_fingerprint(o) for o in ([ball], [moved], [bigger], [])}) == 4


def test_only_obstacles_new_or_moved_since_the_last_check_are_checked(two_link_model):
    """Show a trajectory checked against obstacles needs a check only of those it was not."""
    ball = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.0, 0.0)), radius=0.1)
    wall = Obstacle('wall', 'box', pose_matrix((0.0, -1.0, 0.0)), size=(1.0, 0.1, 0.1))
    moved = Obstacle('ball', 'sphere', pose_matrix((1.0, 1.1, 0.0)), radius=0.1)
    published = checked_against(_published(two_link_model), [ball, wall],
                                obstacles_fingerprint([ball, wall]))
    assert published.fingerprint == obstacles_fingerprint([ball, wall])
    assert unchecked(published, [ball, wall]) == [] and unchecked(published, [wall]) == []
    assert unchecked(published, [moved, wall]) == [moved]
    # Once checked against the moved ball, the old pose counts as new.
    later = checked_against(published, [moved, wall], obstacles_fingerprint([moved, wall]))
    assert unchecked(later, [moved, wall]) == [] and unchecked(later, [ball]) == [ball]


def test_first_look_needs_no_check_when_finished_or_unchanged(two_link_model):
    """Show a run-out trajectory is finished and unchanged obstacles need no check."""
    published = _published(two_link_model, fingerprint=42)
    assert first_look(published, 42, TOOK_EFFECT + 2.5) is Verdict.FINISHED
    assert first_look(published, 42, TOOK_EFFECT + 1.0) is Verdict.UNCHANGED
    assert first_look(published, 43, TOOK_EFFECT + 1.0) is None


def test_remainder_check_sees_an_obstacle_ahead_but_not_one_behind(two_link_model):
    """Show an obstacle on the rest of the sweep blocks it; one on the part done does not."""
    check = RemainderCheck()
    published = _published(two_link_model)
    ahead = [Obstacle('ahead', 'sphere', pose_matrix((0.0, 2.0, 0.0)), radius=0.2)]
    behind = [Obstacle('behind', 'sphere', pose_matrix((2.0, 0.0, 0.0)), radius=0.2)]
    warnings = []
    now = TOOK_EFFECT + 1.0
    assert not check.check(published, ahead, now, warnings.append)
    assert check.check(published, behind, now, warnings.append)
    assert check.check(published, [], now, warnings.append) and warnings == []


def test_decide_keeps_going_replans_or_stops(two_link_model):
    """Show the verdicts: clear, superseded, replan (blocked status), stop (stopped status)."""
    published = _published(two_link_model)
    now = TOOK_EFFECT + 1.0
    assert decide(published, True, False, None, now) == (Verdict.CLEAR, None, '', '')
    assert decide(published, False, True, None, now).verdict is Verdict.SUPERSEDED
    assert decide(published, False, True, None, now).state is None
    replan = decide(published, False, False, None, now)
    assert (replan.verdict, replan.state, replan.status) == (
        Verdict.REPLAN, GoalState.BLOCKED, 'obstacles_changed')
    assert 'at 1.00 s of 2.00 s' in replan.message and replan.message.startswith('goal 7:')
    stop = decide(published, False, False, Refusal('stale_joint_state', 'too old'), now)
    assert (stop.verdict, stop.state, stop.status) == (
        Verdict.STOP, GoalState.STOPPED, 'stale_joint_state')
    assert 'cannot be replanned: too old' in stop.message and 'braking to rest' in stop.message


def test_remainder_follows_the_spline_from_now():
    """Show the re-checked samples start at the commanded state now and end at the goal."""
    rest = MOTION.samples_from(TOOK_EFFECT + 0.5, 0.01)
    np.testing.assert_allclose(rest[0], [np.pi / 8, 0.0])
    np.testing.assert_allclose(rest[-1], [np.pi / 2, 0.0])
    assert np.abs(np.diff(rest, axis=0)).max() <= 0.01
    np.testing.assert_allclose(MOTION.samples_from(TOOK_EFFECT + 5.0, 0.01),
                               [[np.pi / 2, 0.0]])
