# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The emulated joint_trajectory_controller: each refusal rule, its interpolation, replacement."""

import numpy as np
import pytest
from rclpy.clock import Clock, ClockType

from conftest import legacy_stop_messages
from workspace_pf_planner.execution.braking import stop_point
from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.emulator.jtc_node import trajectory_from_msg
from workspace_pf_planner.emulator.jtc_rules import (
    EmulatedController, Trajectory, TrajectoryPoint, validate_trajectory)
from workspace_pf_planner.execution.interpolation import (
    KinematicState, PointTrajectory, segment_state)

JOINTS = ('a', 'b')
NOW = 100.0  # the controller's clock when a message arrives [s]
PERIOD = 0.004  # [s]


def point(t, positions=(0.1, 0.2), **fields):
    """Return a point with positions, and any other field given."""
    return TrajectoryPoint(t, tuple(positions), **{k: tuple(v) for k, v in fields.items()})


def good(**changes):
    """Return an acceptable two-point trajectory, with ``changes`` applied."""
    values = {'joint_names': JOINTS,
              'points': (point(0.5, velocities=(0.1, 0.0)), point(1.0, velocities=(0.0, 0.0))),
              'stamp': 0.0}
    values.update(changes)
    return Trajectory(**values)


def check(trajectory, **options):
    """Return the reason for refusing ``trajectory`` at NOW."""
    return validate_trajectory(trajectory, NOW, JOINTS, **options)


def test_a_complete_trajectory_is_accepted():
    """Show the counterexample all the refusals below differ from: it passes."""
    assert check(good()) is None


def test_partial_joints_refused_unless_allowed():
    """Refuse a message naming a subset of the joints, unless partial goals are allowed."""
    partial = good(joint_names=('a',), points=(point(1.0, (0.3,)),))
    assert check(partial) == "Joints on incoming trajectory don't match the controller joints."
    assert check(partial, allow_partial_joints_goal=True) is None


def test_empty_joint_names_refused():
    """Refuse a message without joint names (with partial goals allowed, its own message)."""
    nameless = good(joint_names=())
    assert check(nameless) == "Joints on incoming trajectory don't match the controller joints."
    assert check(nameless, allow_partial_joints_goal=True) == \
        'Empty joint names on incoming trajectory.'


def test_unknown_joint_refused():
    """Refuse a joint the controller does not have."""
    assert check(good(joint_names=('a', 'c'))) == \
        "Incoming joint c doesn't match the controller's joints."
    assert check(good(joint_names=('b', 'a'))) is None  # any order is fine


def test_empty_trajectory_refused():
    """Refuse a message without points: it does not stop anything."""
    assert check(good(points=())) == 'Empty trajectory received.'


def test_nonzero_end_velocity_refused_unless_allowed():
    """Refuse a last point that still moves, unless the parameter allows it."""
    moving = good(points=(point(1.0, velocities=(0.0, 0.5)),))
    assert check(moving) == ('Velocity of last trajectory point of joint b is not zero: '
                             '0.500000000000000')
    assert check(moving, allow_nonzero_velocity_at_trajectory_end=True) is None
    # Below float's epsilon counts as zero.
    assert check(good(points=(point(1.0, velocities=(1e-8, 0.0)),))) is None


def test_stamp_ending_in_the_past_refused():
    """Refuse a stamped message whose last point is already past; stamp 0 means now."""
    late = good(stamp=NOW - 2.0)
    assert check(late) == ('Received trajectory with non-zero start time (98.000000) that '
                           'ends in the past (99.000000)')
    assert check(good(stamp=NOW - 0.5)) is None  # ends at NOW + 0.5
    assert check(good(stamp=0.0)) is None


def test_times_not_strictly_increasing_refused():
    """Refuse equal or decreasing time_from_start."""
    same = good(points=(point(1.0), point(1.0)))
    assert check(same) == ('Time between points 0 and 1 is not strictly increasing, it is '
                           '1.000000 and 1.000000 respectively')
    assert check(good(points=(point(0.0), point(1.0)))) is None


def test_positions_missing_or_wrong_size_refused():
    """Refuse a point without positions, or with one per joint too few."""
    assert check(good(points=(TrajectoryPoint(1.0),))) == \
        'Mismatch between joint_names size (2) and positions (0) at point #0.'
    assert check(good(points=(point(0.5), point(1.0, (0.1,))))) == \
        'Mismatch between joint_names size (2) and positions (1) at point #1.'


def test_velocities_or_accelerations_of_wrong_size_refused():
    """Refuse velocities or accelerations of the wrong size; empty ones are fine."""
    assert check(good(points=(point(1.0, velocities=(0.0,)),))) == \
        'Mismatch between joint_names size (2) and velocities (1) at point #0.'
    assert check(good(points=(point(1.0, accelerations=(0.0, 0.0, 0.0)),))) == \
        'Mismatch between joint_names size (2) and accelerations (3) at point #0.'
    assert check(good(points=(point(1.0),))) is None


def test_effort_refused():
    """Refuse effort on a position-controlled arm."""
    assert check(good(points=(point(1.0, effort=(0.0, 0.0)),))) == (
        "Trajectories with effort fields are only supported for controllers using the "
        "'effort' command interface.")


def test_refusals_are_recorded_and_keep_the_running_trajectory():
    """Record a refusal with its time, and keep executing what was accepted before."""
    controller = EmulatedController(JOINTS, [0.0, 0.0], PERIOD)
    assert controller.receive(good(points=(point(1.0, (1.0, 1.0)),)), 0.0) is None
    for k in range(50):
        controller.update(k * PERIOD)
    before = controller.command.positions.copy()
    assert controller.receive(good(points=()), 0.2) == 'Empty trajectory received.'
    controller.update(50 * PERIOD)
    assert controller.refusals[0].time == 0.2
    assert controller.refusals[0].reason == 'Empty trajectory received.'
    assert np.all(controller.command.positions > before)  # still moving towards 1


# --- interpolation -------------------------------------------------------------------

REST = KinematicState.at_rest([0.0])


def test_linear_with_positions_only():
    """Interpolate linearly (velocity the slope) when points carry positions only."""
    trajectory = PointTrajectory(np.array([1.0, 2.0]), np.array([[1.0], [3.0]]))
    q, v, a = trajectory.sample_many(np.array([0.5, 1.5]), REST)
    np.testing.assert_allclose(q[:, 0], [0.5, 2.0])
    np.testing.assert_allclose(v[:, 0], [1.0, 2.0])
    np.testing.assert_allclose(a[:, 0], [0.0, 0.0])


def test_cubic_with_velocities():
    """Interpolate with the cubic through both ends' positions and velocities."""
    trajectory = PointTrajectory(np.array([1.0, 2.0]), np.array([[1.0], [2.0]]),
                                 np.array([[0.5], [0.0]]))
    # From (0, 0) to (1, 0.5) over 1 s: q = 2.5 t^2 - 1.5 t^3.
    state = trajectory.sample(0.5, REST)
    np.testing.assert_allclose([state.positions[0], state.velocities[0],
                                state.accelerations[0]], [0.4375, 1.375, 0.5])


def test_quintic_with_accelerations():
    """Interpolate with the quintic when accelerations are given too (rest to rest)."""
    trajectory = PointTrajectory(np.array([1.0]), np.array([[1.0]]), np.array([[0.0]]),
                                 np.array([[0.0]]))
    # q = 10 t^3 - 15 t^4 + 6 t^5.
    q, v, a = trajectory.sample_many(np.array([0.25, 0.5]), REST)
    np.testing.assert_allclose(q[:, 0], [0.103515625, 0.5])
    np.testing.assert_allclose(v[:, 0], [30 * 0.25 ** 2 - 60 * 0.25 ** 3 + 30 * 0.25 ** 4,
                                         1.875])
    np.testing.assert_allclose(a[:, 0], [60 * 0.25 - 180 * 0.25 ** 2 + 120 * 0.25 ** 3, 0.0],
                               atol=1e-12)


def test_segment_from_the_start_state_and_hold_after_the_end():
    """Start from the state given (moving), reach each point, then hold the last one."""
    start = KinematicState(np.array([0.2]), np.array([1.0]), np.array([0.0]))
    trajectory = PointTrajectory(np.array([0.5, 1.0]), np.array([[0.6], [0.8]]),
                                 np.array([[0.4], [0.0]]))
    q, v, _ = trajectory.sample_many(np.array([0.0, 0.5, 1.0, 3.0]), start)
    np.testing.assert_allclose(q[:, 0], [0.2, 0.6, 0.8, 0.8])
    np.testing.assert_allclose(v[:, 0], [1.0, 0.4, 0.0, 0.0])


def test_mixed_fields_pick_the_polynomial_per_segment():
    """Use a cubic only where both ends carry velocities, linear elsewhere, as JTC does."""
    controller = EmulatedController(('a',), [0.0], PERIOD)
    message = Trajectory(('a',), (TrajectoryPoint(1.0, (1.0,), (0.0,)),
                                  TrajectoryPoint(2.0, (3.0,))))
    assert controller.receive(message, 0.0) is None
    controller.update(0.0)
    commanded = {}
    for k in range(1, 500):
        commanded[k] = controller.update(k * PERIOD).positions[0]
    # Cubic rest to rest on the first segment (3 t^2 - 2 t^3), linear on the second.
    t = 99 * PERIOD + PERIOD
    assert commanded[99] == pytest.approx(3 * t ** 2 - 2 * t ** 3)
    t = 374 * PERIOD + PERIOD - 1.0
    assert commanded[374] == pytest.approx(1.0 + 2.0 * t)


def test_command_leads_by_one_period_and_first_point_at_zero_jumps():
    """Command one period ahead; a first point at time 0 away from the arm is a jump."""
    controller = EmulatedController(('a',), [0.0], PERIOD)
    message = Trajectory(('a',), (TrajectoryPoint(0.0, (1.0,)), TrajectoryPoint(1.0, (2.0,))))
    assert controller.receive(message, 0.0) is None
    first = controller.update(10.0)
    assert first.positions[0] == pytest.approx(1.0 + PERIOD)
    assert controller.update(10.5).positions[0] == pytest.approx(1.5 + PERIOD)


def test_future_stamp_starts_later():
    """Take a non-zero stamp on the controller's clock: the first segment ends at it."""
    controller = EmulatedController(('a',), [0.0], PERIOD)
    message = Trajectory(('a',), (TrajectoryPoint(1.0, (1.0,)),), stamp=11.0)
    assert controller.receive(message, 10.0) is None
    controller.update(10.0)
    # Linear from 0 at 10 s to 1 at 12 s.
    assert controller.update(11.0 - PERIOD).positions[0] == pytest.approx(0.5)
    assert controller.update(13.0).positions[0] == pytest.approx(1.0)


def test_partial_goal_holds_the_joints_left_out():
    """Hold the commanded position of joints a partial goal leaves out."""
    controller = EmulatedController(JOINTS, [0.3, -0.2], PERIOD, allow_partial_joints_goal=True)
    assert controller.receive(Trajectory(('b',), (TrajectoryPoint(1.0, (0.4,)),)), 0.0) is None
    for k in range(400):
        state = controller.update(k * PERIOD)
    np.testing.assert_allclose(state.positions, [0.3, 0.4])


def test_replacement_mid_motion_starts_from_the_commanded_state():
    """Replace a running trajectory at the next update, from the command reached then."""
    controller = EmulatedController(('a',), [0.0], PERIOD)
    first = Trajectory(('a',), (TrajectoryPoint(2.0, (1.0,), (0.0,)),))
    assert controller.receive(first, 0.0) is None
    for k in range(250):
        controller.update(k * PERIOD)
    moving = controller.command
    assert moving.velocities[0] > 0.3  # mid-motion
    second = Trajectory(('a',), (TrajectoryPoint(1.0, (0.0,), (0.0,)),))
    assert controller.receive(second, 249.5 * PERIOD) is None
    # Before the next update nothing changes; at it, the cubic starts from the command.
    state = controller.update(250 * PERIOD)
    q, v, _ = segment_state(moving.positions, moving.velocities, moving.accelerations,
                            np.array([0.0]), np.array([0.0]), np.array([0.0]), 1.0, PERIOD, 3)
    np.testing.assert_allclose(state.positions, q)
    np.testing.assert_allclose(state.velocities, v)
    # Continuous: the step is what the velocity covers in one period.
    assert abs(state.positions[0] - moving.positions[0]) < 1.01 * moving.velocities[0] * PERIOD
    for k in range(251, 600):
        state = controller.update(k * PERIOD)
    assert state.positions[0] == pytest.approx(0.0)
    assert state.velocities[0] == pytest.approx(0.0)
    assert len(controller.steps) == 600


def test_a_message_taken_after_later_updates_starts_at_its_arrival():
    """Start a message that arrived before updates that missed it at its arrival.

    The replacement runs from the first trajectory's command at the arrival: the same motion
    as when the controller takes it at the update right after.
    """
    first = Trajectory(('a',), (TrajectoryPoint(2.0, (1.0,), (0.0,)),))
    second = Trajectory(('a',), (TrajectoryPoint(1.0, (0.0,), (0.0,)),))
    arrival, late = 250 * PERIOD, 300

    def run(taken):
        controller = EmulatedController(('a',), [0.0], PERIOD)
        assert controller.receive(first, 0.0) is None
        for k in range(taken):
            controller.update(k * PERIOD)
        assert controller.receive(second, arrival) is None
        return [controller.update(k * PERIOD) for k in range(taken, 500)]

    on_time, taken_late = run(250), run(late)
    for prompt, delayed in zip(on_time[late - 250:], taken_late):
        np.testing.assert_allclose(delayed.positions, prompt.positions, atol=1e-12)
        np.testing.assert_allclose(delayed.velocities, prompt.velocities, atol=1e-12)


# --- the planner's stop messages today -------------------------------------------------

def test_the_old_stop_messages_are_refused():
    """Refuse both stops the node published up to 0.1.0: empty, and a hold stamped now."""
    clock = Clock(clock_type=ClockType.ROS_TIME)
    controller = EmulatedController(JOINTS, [0.0, 0.0], PERIOD)
    moving = Trajectory(JOINTS, (TrajectoryPoint(4.0, (1.0, 1.0), (0.0, 0.0)),))
    assert controller.receive(moving, clock.now().nanoseconds * 1e-9) is None
    # As the node's re-check published them: joint names, stamp now on its clock.
    empty, hold = legacy_stop_messages(JOINTS, [0.1, 0.1], clock.now().to_msg())
    arrival = clock.now().nanoseconds * 1e-9  # later than both stamps
    assert controller.receive(trajectory_from_msg(empty), arrival) == \
        'Empty trajectory received.'
    reason = controller.receive(trajectory_from_msg(hold), arrival)
    stamp = hold.header.stamp.sec + hold.header.stamp.nanosec * 1e-9
    assert reason == (f'Received trajectory with non-zero start time ({stamp:f}) that ends '
                      f'in the past ({stamp:f})')
    assert [r.reason for r in controller.refusals] == ['Empty trajectory received.', reason]
    # The stop the node publishes now: the brake's point, stamp 0, is what a controller takes.
    state = controller.update(arrival)
    start = KinematicState(state.positions, state.velocities, np.zeros(len(JOINTS)))
    stop = stop_point(start, JointLimits([2.0, 2.0], [2.0, 2.0], [20.0, 20.0]))
    brake = conv.trajectory_to_msg(stop.trajectory, JOINTS)
    assert brake.header.stamp.sec == 0 and brake.header.stamp.nanosec == 0
    assert controller.receive(trajectory_from_msg(brake), arrival) is None
    ticks = int(stop.time / PERIOD) + 3
    rest = [controller.update(arrival + PERIOD * (k + 1)) for k in range(ticks)]
    np.testing.assert_allclose(rest[-1].positions, stop.state.positions, atol=1e-9)
    np.testing.assert_allclose(rest[-1].velocities, 0.0, atol=1e-9)


def test_accelerations_without_velocities_command_zeros():
    """Command zeros where both ends carry accelerations but not velocities, as JTC does."""
    controller = EmulatedController(('a',), [0.5], PERIOD)
    message = Trajectory(('a',), (TrajectoryPoint(1.0, (1.0,), (), (0.0,)),
                                  TrajectoryPoint(2.0, (2.0,), (), (0.0,))))
    assert controller.receive(message, 0.0) is None
    # The measured state's missing accelerations become zeros, so the first segment too.
    assert controller.update(0.0).positions[0] == 0.0
    assert controller.update(1.5).positions[0] == 0.0
    assert controller.update(2.5).positions[0] == 2.0  # holds the last point


def test_interpolate_from_desired_state_keeps_the_commanded_acceleration():
    """Start from the last command and its time, acceleration included, with that option."""
    controller = EmulatedController(('a',), [0.0], PERIOD, interpolate_from_desired_state=True)
    quintic = (TrajectoryPoint(2.0, (1.0,), (0.0,), (0.0,)),)
    assert controller.receive(Trajectory(('a',), quintic), 0.0) is None
    for k in range(100):
        controller.update(k * PERIOD)
    moving = controller.command
    assert abs(moving.accelerations[0]) > 0.1
    assert controller.receive(Trajectory(('a',), quintic), 99.5 * PERIOD) is None
    state = controller.update(100 * PERIOD)
    # From the command of the previous update (its time 99 periods) to 1.0 at 100 periods + 2 s.
    q, v, a = segment_state(moving.positions, moving.velocities, moving.accelerations,
                            np.array([1.0]), np.array([0.0]), np.array([0.0]),
                            2.0 + PERIOD, 2 * PERIOD, 5)
    np.testing.assert_allclose([state.positions, state.velocities, state.accelerations],
                               [q, v, a])
