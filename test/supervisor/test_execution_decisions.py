# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's execution decisions: brakes within the limits, plans behind a running brake."""

import numpy as np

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


def test_a_plan_after_a_running_brake_starts_with_its_stop_point():
    """Show a plan published while the brake runs puts the stop point first, at its rest time."""
    rest = KinematicState.at_rest([0.0, 0.0])
    motion = CommandedMotion(PointTrajectory(np.array([1.0]), np.array([[0.5, 0.0]]),
                                             np.zeros((1, 2)), np.zeros((1, 2))), rest, 0.0)
    brake = execution.brake(motion, LIMITS, 0.5, BOUNDS)
    stop = brake.stop.state.positions
    plan = PointTrajectory(np.array([0.5, 1.0]), np.array([stop, stop + [0.1, 0.0]]),
                           np.zeros((2, 2)), np.zeros((2, 2)))
    later = brake.took_effect + 0.5 * brake.stop.time
    behind = execution.after_brake(brake, plan, later)
    remaining = brake.rest_time - later
    np.testing.assert_allclose(behind.times, [remaining, remaining + 0.5, remaining + 1.0])
    np.testing.assert_allclose(behind.positions[0], stop)
    assert execution.after_brake(brake, plan, brake.rest_time + 1.0) is plan
