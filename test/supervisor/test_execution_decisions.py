# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's execution decisions: brakes within the limits, plans behind a running brake."""

import numpy as np
import pytest

from workspace_pf_planner.execution.commanded import CommandedMotion
from workspace_pf_planner.execution.interpolation import KinematicState, PointTrajectory
from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.supervisor import execution

LIMITS = JointLimits([1.0, 1.0], [2.0, 2.0], [20.0, 20.0])
BOUNDS = (np.array([-1.0, -1.0]), np.array([1.0, 1.0]))


def test_a_measured_jump_brakes_at_the_limits_inside_the_joint_limits():
    """Show a measured speed far beyond the limits is not believed and the stop stays inside."""
    jump = KinematicState(np.array([0.9, 0.0]), np.array([75.0, 0.0]), np.zeros(2))
    brake = execution.brake_measured(jump, LIMITS, 10.0, BOUNDS)
    assert brake is not None
    assert np.all(np.abs(brake.start.velocities) <= LIMITS.velocity)
    assert np.all(brake.stop.state.positions <= BOUNDS[1])
    assert np.all(brake.stop.trajectory.positions <= BOUNDS[1])


def test_an_arm_at_rest_needs_no_brake():
    """Show no brake is made for a motion that has ended or an arm that does not move."""
    rest = KinematicState.at_rest([0.0, 0.0])
    assert execution.brake_measured(rest, LIMITS, 0.0, BOUNDS) is None
    motion = CommandedMotion(PointTrajectory(np.array([1.0]), np.array([[0.5, 0.0]]),
                                             np.zeros((1, 2)), np.zeros((1, 2))), rest, 0.0)
    assert execution.brake(motion, LIMITS, 2.0, BOUNDS) is None
    assert execution.brake(motion, LIMITS, 0.5, BOUNDS) is not None


def test_a_plan_behind_a_running_brake_waits_for_its_rest():
    """Show a plan that starts at a stop point goes out when the brake has ended."""
    rest = KinematicState.at_rest([0.0, 0.0])
    motion = CommandedMotion(PointTrajectory(np.array([1.0]), np.array([[0.5, 0.0]]),
                                             np.zeros((1, 2)), np.zeros((1, 2))), rest, 0.0)
    brake = execution.brake(motion, LIMITS, 0.5, BOUNDS)
    later = brake.took_effect + 0.5 * brake.stop.time
    assert execution.wait_behind(brake, later) == pytest.approx(brake.rest_time - later)
    assert execution.wait_behind(brake, brake.rest_time - 0.5 * execution.REST_SLACK) == 0.0
    assert execution.wait_behind(brake, brake.rest_time + 1.0) == 0.0
    assert execution.wait_behind(None, later) == 0.0


# A motion that leaves rest, cruises at joint 0's velocity limit and comes to rest at 3 s.
CRUISE = CommandedMotion(PointTrajectory(
    np.array([1.0, 2.0, 3.0]), np.array([[0.5, 0.25], [1.5, 0.75], [2.0, 1.0]]),
    np.array([[1.0, 0.5], [1.0, 0.5], [0.0, 0.0]]), np.zeros((3, 2))),
    KinematicState.at_rest([0.0, 0.0]), 0.0)
WIDE = (np.array([-5.0, -5.0]), np.array([5.0, 5.0]))
STALE = np.array([0.1, 0.05])  # the goal's snapshot, taken while the arm moved


def peak_speed(brake, taken):
    """Return the largest speed / limit of a stop run by a controller from ``taken``."""
    times = np.linspace(0.0, brake.stop.time, 400)
    _, v, _ = brake.stop.trajectory.sample_many(times, taken)
    return float(np.max(np.abs(v) / LIMITS.velocity))


def test_a_plan_starts_where_the_command_leaves_the_arm_not_at_the_snapshot():
    """Show a followed arm's plan starts at the stop of its command, or the end it holds."""
    # Leaving rest: slow for a moment, yet it moves on; it is stopped, not planned from.
    start = execution.plan_start(CRUISE, None, True, STALE, None, LIMITS, 0.001, WIDE)
    assert start.why == 'brake' and start.brake is not None
    np.testing.assert_allclose(start.positions, start.brake.stop.state.positions)
    assert np.max(np.abs(start.positions - CRUISE.state_at(0.001).positions)) < 1e-3
    moving = execution.plan_start(CRUISE, None, True, STALE, None, LIMITS, 1.5, WIDE)
    assert moving.why == 'brake' and moving.positions[0] > CRUISE.state_at(1.5).positions[0]
    ended = execution.plan_start(CRUISE, None, True, STALE, None, LIMITS, 3.5, WIDE)
    assert ended.why == 'hold' and ended.brake is None
    np.testing.assert_allclose(ended.positions, [2.0, 1.0])
    sent = moving.brake
    behind = execution.plan_start(sent.motion, sent, True, STALE, None, LIMITS, 1.6, WIDE)
    assert behind.why == 'stop point' and behind.brake is None
    np.testing.assert_allclose(behind.positions, sent.stop.state.positions)


def test_an_arm_this_node_does_not_move_is_stopped_from_its_newest_state():
    """Show a measured moving arm is braked from its newest state; one at rest starts there."""
    newest = KinematicState(np.array([0.4, 0.2]), np.array([0.5, 0.0]), np.zeros(2))
    start = execution.plan_start(None, None, False, STALE, newest, LIMITS, 0.0, WIDE)
    assert start.why == 'brake' and start.positions[0] > 0.4
    rest = KinematicState.at_rest([0.4, 0.2])
    for measured in (rest, None):
        start = execution.plan_start(None, None, False, STALE, measured, LIMITS, 0.0, WIDE)
        assert start.why == 'measured' and start.brake is None
        np.testing.assert_allclose(start.positions, STALE)


def test_a_plan_goes_out_only_behind_the_command_it_continues():
    """Show a plan must start at the stop point it follows, or after the command's end."""
    brake = execution.brake(CRUISE, LIMITS, 1.5, WIDE)
    stop = brake.stop.state.positions
    assert execution.continues(stop, brake, brake.motion, 1.6)
    assert execution.continues(stop, brake, brake.motion, brake.rest_time + 5.0)
    # Another stop was sent meanwhile (an abort, a re-check): the arm goes elsewhere.
    assert not execution.continues(stop + [0.01, 0.0], brake, brake.motion, 1.6)
    # No stop, and the command still runs: the arm has left the plan's start.
    assert not execution.continues(CRUISE.state_at(1.5).positions, None, CRUISE, 1.5)
    assert execution.continues(np.array([2.0, 1.0]), None, CRUISE, 3.0)
    assert execution.continues(STALE, None, None, 0.0)


def test_a_stop_goes_out_only_while_the_arm_is_near_the_state_it_was_computed_from():
    """Show a stop taken within the publish window keeps the limits and a late one does not."""
    for moment in (0.05, 0.3, 1.0, 1.5, 2.5):
        brake = execution.brake(CRUISE, LIMITS, moment, WIDE)
        taken = CRUISE.state_at(moment + execution.PUBLISH_WINDOW)
        assert peak_speed(brake, taken) <= 1.001
    assert execution.on_time(1.0, 1.0 + 0.5 * execution.PUBLISH_WINDOW)
    assert not execution.on_time(1.0, 1.0 + 2 * execution.PUBLISH_WINDOW)
    assert not execution.on_time(1.0, 1.0 - 2 * execution.PUBLISH_WINDOW)  # early
    # The defect this prevents: computed as the arm left rest, sent after it sped up.
    brake = execution.brake(CRUISE, LIMITS, 0.05, WIDE)
    assert peak_speed(brake, CRUISE.state_at(0.7)) > 2.0


def test_a_stop_is_computed_ahead_by_how_long_computing_the_last_took():
    """Show the lead follows a slower machine at once, a faster one by halves, up to a cap."""
    assert execution.next_lead(0.0, 0.03) == 0.03
    assert execution.next_lead(0.04, 0.01) == 0.02
    assert execution.next_lead(0.0, 5.0) == execution.MAX_LEAD


def test_a_stop_keeps_the_joint_limits_the_motion_runs_up_to():
    """Show a stop of a motion ending at a joint limit never passes it as the controller runs."""
    bounds = (np.array([-5.0, -5.0]), np.array([2.0, 1.0]))  # CRUISE ends at both limits
    for moment in (1.5, 2.0, 2.4, 2.7, 2.9):
        brake = execution.brake(CRUISE, LIMITS, moment, bounds)
        t = np.linspace(0.0, brake.stop.time, 2001)
        q, v, _ = brake.stop.trajectory.sample_many(t, brake.start)
        assert np.all(q <= bounds[1]) and np.all(np.abs(v) <= LIMITS.velocity * (1 + 1e-9))
