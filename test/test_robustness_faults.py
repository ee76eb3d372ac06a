# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Injected faults: stale state, long plans, pre-emption, moved obstacles, a stalled arm.

The PlannerNode runs in this process on its own executor thread; a client node in the same
context, on another, is the robot: an arm under an emulated joint_trajectory_controller that
executes the trajectories and publishes its joint states, and the source of obstacles, goals
and robot descriptions, over Fast DDS (loopback, this module's domain). What the node
publishes is recorded; what the controller took and commanded is checked.
"""

import collections
import threading
import time

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from robustness_support import check_trajectory, init_context, InProcessNode, record_counts
from robustness_support import check_executed, executed_samples, TWO_LINK_URDF
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.spinning import SpinningThread
from workspace_pf_planner.emulator.jtc_node import arrival_time, trajectory_from_msg
from workspace_pf_planner.emulator.jtc_rules import EmulatedController
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.robot_model import RobotModel

# Over DDS or a colcon build: seconds per test.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]
URDF = TWO_LINK_URDF.read_text()
JOINTS = ['joint1', 'joint2']
START = [0.0, 0.0]
CYCLE = 0.01  # the emulated controller's update period [s]
GOAL = [1.6, -0.6]
FAULTS = collections.OrderedDict()  # fault -> what the node did, for ROBUSTNESS.md


@pytest.fixture(scope='module', autouse=True)
def faults():
    """Write the injected faults and outcomes (for ROBUSTNESS.md), at the end."""
    yield FAULTS
    record_counts('test_robustness_faults', dict(FAULTS))


class Robot:
    """The client side: an arm under an emulated joint_trajectory_controller, and obstacles.

    Its timer is the controller's cycle (100 Hz): the arm reports the state it reached
    (the last command) on ``joint_states``, then the controller (``EmulatedController``)
    computes the next command from the trajectory it took from ``joint_trajectory``. The
    obstacles go out every 5 cycles.
    """

    def __init__(self, context):
        """Create the client node, its subscription and its timer."""
        self.node = rclpy.create_node('fault_injector', context=context)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.description = self.node.create_publisher(String, 'robot_description', latched)
        self.joint_states = self.node.create_publisher(JointState, 'joint_states', 10)
        self.obstacles = self.node.create_publisher(MarkerArray, 'obstacles', 10)
        self.goal = self.node.create_publisher(JointState, 'workspace_pf_planner/goal', 10)
        self.controller = EmulatedController(tuple(JOINTS), np.array(START), CYCLE)
        self.lock = threading.Lock()
        self.reporting = True  # False: the arm's joint states stop (the controller runs on)
        self.stalled = None  # positions the arm reports, stuck, whatever it is commanded
        self.received = []  # [message, the controller's state when it took it, or None]
        self.markers = MarkerArray()
        self.sent = 0
        self.node.create_subscription(JointTrajectory, 'joint_trajectory', self._on_trajectory,
                                      10)
        self.node.create_timer(CYCLE, self._tick)

    def now(self):
        """Return the node clock [s], the controller's and the planner's clock."""
        return self.node.get_clock().now().nanoseconds * 1e-9

    def _on_trajectory(self, msg, info):
        # This thread shares the interpreter with the planner and may take a message late.
        arrival = arrival_time(info, self.now())
        with self.lock:
            self.controller.receive(trajectory_from_msg(msg), arrival)
            self.received.append([msg, None])

    def _tick(self):
        stamp = self.node.get_clock().now()
        with self.lock:
            start = self.controller.pending_start()
            for entry in self.received:  # the ones this cycle takes start there
                if entry[1] is None:
                    entry[1] = start
            measured = self.controller.command
            self.controller.update(stamp.nanoseconds * 1e-9)
            reporting, stalled = self.reporting, self.stalled
        if reporting and stalled is not None:
            msg = JointState(name=JOINTS, position=list(stalled), velocity=[0.0, 0.0])
            msg.header.stamp = stamp.to_msg()
            self.joint_states.publish(msg)
        elif reporting:
            msg = JointState(name=JOINTS, position=measured.positions.tolist(),
                             velocity=measured.velocities.tolist())
            msg.header.stamp = stamp.to_msg()
            self.joint_states.publish(msg)
        self.sent += 1
        if self.sent % 5 == 0:
            self.obstacles.publish(self.markers)

    def start_of(self, msg):
        """Return the controller's state when it took ``msg`` (waits a few cycles)."""
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            with self.lock:
                for entry in self.received:
                    if entry[0] == msg and entry[1] is not None:
                        return entry[1]
            time.sleep(CYCLE)
        raise AssertionError('the controller never took the trajectory')

    def state(self):
        """Return the arm's state now (the last command)."""
        with self.lock:
            return self.controller.command

    def wait_at_rest(self, timeout=15.0):
        """Wait until the controller has nothing left to run; return the arm's positions."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                done = self.controller.finished(self.now())
                state = self.controller.command
            if done and np.abs(state.velocities).max() < 1e-9:
                return state.positions.copy()
            time.sleep(0.02)
        raise AssertionError('the arm did not come to rest')

    def refusals(self):
        """Return the controller's refusals so far."""
        with self.lock:
            return list(self.controller.refusals)


@pytest.fixture(scope='module')
def system():
    """The planner node and the robot, each spinning on an executor thread of its own.

    Its own thread keeps the arm's control cycle from waiting behind the planner's callbacks.
    """
    context = init_context()
    planner = InProcessNode(context, robot_description=URDF, joint_state_timeout=0.5,
                            time_limit=2.0, publish_markers=True)
    robot = Robot(context)
    spinning = [SpinningThread(context, [planner.node]), SpinningThread(context, [robot.node])]
    deadline = time.monotonic() + 20
    while planner.node.count_publishers('joint_states') == 0 or \
            robot.goal.get_subscription_count() == 0 or \
            planner.node._counts['joint_states_received'] == 0:
        assert time.monotonic() < deadline, 'the nodes did not discover each other'
        time.sleep(0.05)
    yield planner, robot
    for each in spinning:
        each.stop()
    robot.node.destroy_node()
    planner.destroy()
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope='module')
def model():
    """The two-link model, read independently of the node."""
    return RobotModel.from_urdf_file(str(TWO_LINK_URDF))


@pytest.fixture(scope='module')
def geometry(model):
    """The two-link robot's collision geometry, built once, not while the arm moves.

    The node runs in this process: building it during a motion held the interpreter from
    the node's and the robot's threads long enough to make the joint states look stale.
    """
    return RobotGeometry(model)


def _send_goal(planner, robot, q):
    with planner.node._lock:
        seq = planner.node._goal_seq + 1
    robot.goal.publish(JointState(name=JOINTS, position=list(q)))
    return seq


def _wait_state(planner, seq, state, timeout=10.0):
    assert planner.status.wait_for(
        lambda _: any(s[0] == state for s in planner.statuses(seq)), timeout), \
        f'goal {seq} never {state}: {planner.statuses(seq)}'
    return [s for s in planner.statuses(seq) if s[0] == state][0]


def _after_blocked(planner, seq, timeout=10.0):
    """The status (state, values, message) that ends the replan of goal ``seq``."""
    def ended():
        states = [s[0] for s in planner.statuses(seq)]
        return 'blocked' in states and any(
            s in ('reached', 'stopped', 'preempted') for s in states[states.index('blocked'):])
    assert planner.status.wait_for(lambda _: ended(), timeout), planner.statuses(seq)
    statuses = planner.statuses(seq)
    index = [s[0] for s in statuses].index('blocked')
    return [s for s in statuses[index:] if s[0] in ('reached', 'stopped', 'preempted')][0]


def _slow(planner):
    """Make the next plans slow (tiny steps until the time limit, no direct motion)."""
    planner.node.set_parameters([Parameter('step_size', value=1e-5),
                                 Parameter('try_direct_motion', value=False),
                                 Parameter('escape_local_minima', value=False),
                                 Parameter('max_iterations', value=10_000_000)])


def _fast(planner):
    planner.node.set_parameters([Parameter('step_size', value=0.01),
                                 Parameter('try_direct_motion', value=True),
                                 Parameter('escape_local_minima', value=True),
                                 Parameter('max_iterations', value=5000)])


def _box_marker(ns, marker_id, centre, size):
    m = Marker(ns=ns, id=marker_id, type=Marker.CUBE, action=Marker.ADD)
    m.header.frame_id = 'base_link'
    m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(c) for c in centre)
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = size
    return m


def test_stale_joint_state_is_refused(system):
    """Show a goal is refused, saying how old the state is, once joint states stop."""
    planner, robot = system
    robot.reporting = False
    time.sleep(0.8)
    seq = _send_goal(planner, robot, GOAL)
    state, values, message = planner.final(seq)
    robot.reporting = True
    assert state == 'rejected' and values['status'] == 'stale_joint_state'
    assert 's old' in message and 'joint_state_timeout 0.5' in message
    FAULTS['joint states stop for 0.8 s (timeout 0.5 s)'] = f'goal rejected: {message}'
    time.sleep(0.2)


def test_joint_states_keep_flowing_during_a_long_plan(system):
    """Show the executor keeps taking joint states (100 Hz) while a 2 s plan runs."""
    planner, robot = system
    _slow(planner)
    try:
        seq = _send_goal(planner, robot, GOAL)
        _wait_state(planner, seq, 'planning')
        before, t0 = planner.node._counts['joint_states_received'], time.monotonic()
        sent0 = robot.sent
        state, values, message = planner.final(seq, timeout=15)
        received = planner.node._counts['joint_states_received'] - before
        elapsed, sent = time.monotonic() - t0, robot.sent - sent0
    finally:
        _fast(planner)
    assert state == 'failed' and values['status'] == 'timeout', message
    # The arm's 100 Hz cycle has a thread of its own; a starved machine slows it too, so the
    # node is held to what was sent, and the arm to a rate that makes it a flood.
    assert elapsed > 1.5 and sent >= 50 * elapsed, (sent, elapsed)
    assert received >= 0.7 * sent, (received, sent, elapsed)
    FAULTS['a 2 s plan (timeout) while joint states arrive at 100 Hz'] = \
        f'{received} of {sent} joint states taken in {elapsed:.2f} s of planning ' \
        f'({received / elapsed:.0f} Hz); goal failed: timeout'


def test_new_goal_preempts_the_running_plan(system, model, geometry):
    """Show a second goal pre-empts a running plan (status says so) and is itself reached."""
    planner, robot = system
    _slow(planner)
    first = _send_goal(planner, robot, GOAL)
    _wait_state(planner, first, 'planning')
    _fast(planner)
    published = len(planner.trajectory.messages)
    second = _send_goal(planner, robot, [-0.8, 0.4])
    state, values, message = planner.final(first)
    assert state == 'preempted' and values['status'] == 'preempted'
    assert f'pre-empted by goal {second}' in message
    state2, values2, message2 = planner.final(second)
    assert state2 == 'reached', message2
    assert planner.trajectory.wait_for(lambda m: len(m) > published, 5)
    world = CollisionWorld(geometry, ())
    msg = planner.trajectory.messages[-1]
    start = robot.start_of(msg)
    np.testing.assert_allclose(start.positions, START, atol=1e-9)  # the arm was at rest
    check_trajectory(msg, world, model, np.array([-0.8, 0.4]), start)
    assert len(planner.trajectory.messages) == published + 1  # nothing from the first goal
    _wait_state(planner, second, 'succeeded')
    np.testing.assert_allclose(robot.wait_at_rest(), [-0.8, 0.4], atol=0.01)
    assert robot.refusals() == []
    FAULTS['a new goal while a plan runs'] = f'first goal: {message}; second: reached, ' \
        'executed by the emulated controller'


def test_plan_uses_the_snapshot_taken_when_the_goal_arrived(system):
    """Show obstacles arriving during a plan are not in it: the plan keeps its snapshot."""
    planner, robot = system
    robot.markers = MarkerArray(markers=[_box_marker('snap', 0, (0.0, -1.5, 0.0),
                                                     (0.2, 0.2, 1.0))])
    time.sleep(0.3)
    _slow(planner)
    try:
        seq = _send_goal(planner, robot, GOAL)
        _, _, accepted = _wait_state(planner, seq, 'accepted')
        robot.markers = MarkerArray(markers=[
            _box_marker('snap', 0, (0.0, -1.5, 0.0), (0.2, 0.2, 1.0)),
            _box_marker('snap', 1, (-1.5, 0.0, 0.0), (0.2, 0.2, 1.0))])
        time.sleep(0.3)
        with planner.node._lock:
            now = len(planner.node._store.snapshot(time.monotonic(),
                                                   planner.node._resolver())[0])
        planner.final(seq, timeout=15)
    finally:
        _fast(planner)
    assert '1 obstacles' in accepted and now == 2
    FAULTS['obstacles change while a plan runs'] = \
        'the plan keeps the snapshot taken at acceptance (1 obstacle; 2 known meanwhile)'
    robot.markers = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
    time.sleep(0.3)


def _reach(planner, robot, goal):
    published = len(planner.trajectory.messages)
    seq = _send_goal(planner, robot, goal)
    state, values, message = planner.final(seq)
    assert state == 'reached', message
    # A motion the node still counts as running is stopped first (the rest of its points):
    # the goal's trajectory is then the second message, the one that ends at the goal.
    assert planner.trajectory.wait_for(
        lambda m: len(m) > published and
        np.allclose(m[-1].points[-1].positions, goal, atol=0.01), 5)
    messages = planner.trajectory.messages
    return seq, messages[-1], len(messages)


def _slow_motion(planner, scaling):
    """Make the next trajectories slower: seconds of motion to drop an obstacle into."""
    planner.node.set_parameters([Parameter('velocity_scaling', value=scaling)])


def _tip(model, q):
    T = model.link_pose_array(np.asarray(q, dtype=float))
    return T[model.link_index('tool_link'), :3, 3]


def _check_brake(planner, robot, model, count, world, since):
    """Assert message ``count`` is a stop the controller runs to rest, without a jump.

    Points of the motion's path ending at rest, taken while the arm moved; the braking spline
    is valid in ``world``; the arm comes to rest at its last point; the commands since
    ``since`` never jump.

    Returns:
        The stop message.
    """
    assert planner.trajectory.wait_for(lambda m: len(m) >= count + 1, 5)
    stop = planner.trajectory.messages[count]
    assert len(stop.points) >= 1 and list(stop.joint_names) == JOINTS
    assert list(stop.points[-1].velocities) == [0.0, 0.0]
    assert list(stop.points[-1].accelerations) == [0.0, 0.0]
    start = robot.start_of(stop)
    assert np.abs(start.velocities).max() > 1e-3, 'the arm was moving when it was stopped'
    check_trajectory(stop, world, model, start=start)
    return stop


def _behind_brake(stop, start):
    """Assert a trajectory taken at controller state ``start`` went out once ``stop`` ended.

    The arm was at (or, where the controller took the brake a little later than the node
    reckoned, within a few ms of) the stop's rest point, nearly still.
    """
    rest = np.array(stop.points[-1].positions)
    assert np.abs(start.positions - rest).max() < 0.01, (start.positions, rest)
    assert np.abs(start.velocities).max() < 0.1, start.velocities


def test_obstacle_on_the_goal_after_publication_stops_the_robot(system, model, geometry):
    """Show a box dropped on the goal brakes the moving arm to rest and says 'stopped'."""
    planner, robot = system
    robot.markers = MarkerArray()
    time.sleep(0.2)
    _slow_motion(planner, 0.3)
    try:
        since = robot.now()
        seq, trajectory, count = _reach(planner, robot, GOAL)
        tip = _tip(model, GOAL)
        box = _box_marker('moved', 0, tip, (0.3, 0.3, 1.0))
        robot.markers = MarkerArray(markers=[box])
        _, _, blocked = _wait_state(planner, seq, 'blocked', timeout=5)
        state, values, message = _after_blocked(planner, seq)
    finally:
        _slow_motion(planner, 1.0)
    assert 'collide with the rest of its trajectory' in blocked and 'braking' in blocked
    assert state == 'stopped' and values['status'] == 'goal_in_collision', message
    assert 'the arm stays where the brake brings it to rest' in message
    obstacle = Obstacle('box', 'box', conv.pose_to_matrix(box.pose), size=(0.3, 0.3, 1.0))
    world = CollisionWorld(geometry, [obstacle])
    stop = _check_brake(planner, robot, model, count, world, since)
    np.testing.assert_allclose(robot.wait_at_rest(), stop.points[-1].positions, atol=1e-9)
    check_executed(robot.controller.steps, model, since)
    time.sleep(0.3)
    assert len(planner.trajectory.messages) == count + 1 and robot.refusals() == []
    FAULTS['a box dropped on the goal while the arm moves'] = \
        'status blocked, then stopped (goal_in_collision): one stop point along the motion, ' \
        'taken by the emulated controller; the arm comes to rest there without a jump'
    robot.markers = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
    time.sleep(0.3)


def test_obstacle_change_without_a_fresh_state_brakes_without_a_replan(system, model, geometry):
    """Show a blocked trajectory is not replanned from a stale state: braked, 'stopped'."""
    planner, robot = system
    robot.markers = MarkerArray()
    robot.wait_at_rest()
    time.sleep(0.2)
    _slow_motion(planner, 0.3)
    try:
        since = robot.now()
        seq, trajectory, count = _reach(planner, robot, GOAL)
        robot.reporting = False  # the joint states stop (joint_state_timeout is 0.5 s)
        time.sleep(0.8)
        tip = _tip(model, GOAL)
        robot.obstacles.publish(MarkerArray(markers=[_box_marker('moved', 0, tip,
                                                                 (0.3, 0.3, 1.0))]))
        state, values, message = _wait_state(planner, seq, 'stopped', timeout=5)
        assert values['status'] == 'stale_joint_state', message
        assert 'collide with the rest of its trajectory' in message
        assert 'cannot be replanned' in message and 's old' in message
        assert 'braking to rest along its motion' in message
        stop = _check_brake(planner, robot, model, count,
                            CollisionWorld(geometry, ()), since)
        np.testing.assert_allclose(robot.wait_at_rest(), stop.points[-1].positions, atol=1e-9)
        check_executed(robot.controller.steps, model, since)
        assert not any(s[0] == 'replanning' for s in planner.statuses(seq))
        assert len(planner.trajectory.messages) == count + 1 and robot.refusals() == []
    finally:
        robot.reporting = True
        _slow_motion(planner, 1.0)
        robot.markers = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
        time.sleep(0.5)
    FAULTS['a box dropped on the goal after the joint states stopped'] = \
        'status stopped (stale_joint_state), no replan: one stop point along the motion, ' \
        'the arm comes to rest there'


def test_obstacle_across_the_path_after_publication_replans(system, model, geometry):
    """Show a ball dropped mid-path brakes the arm, then a verified replan once it rests."""
    planner, robot = system
    robot.wait_at_rest()
    _slow_motion(planner, 0.3)
    try:
        since = robot.now()
        seq, trajectory, count = _reach(planner, robot, GOAL)
        _, q, _ = executed_samples(trajectory, robot.start_of(trajectory))
        middle = _tip(model, q[len(q) * 2 // 3])
        ball = Marker(ns='moved', id=1, type=Marker.SPHERE, action=Marker.ADD)
        ball.header.frame_id = 'base_link'
        ball.pose.position.x, ball.pose.position.y = float(middle[0]), float(middle[1])
        ball.pose.orientation.w = 1.0
        ball.scale.x = ball.scale.y = ball.scale.z = 0.2
        robot.markers = MarkerArray(markers=[ball])
        _wait_state(planner, seq, 'blocked', timeout=5)
        _wait_state(planner, seq, 'replanning', timeout=5)
        state, values, message = _after_blocked(planner, seq)
    finally:
        _slow_motion(planner, 1.0)
    obstacle = Obstacle('ball', 'sphere', conv.pose_to_matrix(ball.pose), radius=0.1)
    world = CollisionWorld(geometry, [obstacle])
    stop = _check_brake(planner, robot, model, count, world, since)
    if state == 'reached':
        assert values.get('replanned') == 'true' and 'replanned' in message
        assert planner.trajectory.wait_for(lambda m: len(m) >= count + 2, 5)
        new = planner.trajectory.messages[count + 1]
        check_trajectory(new, world, model, np.array(GOAL), robot.start_of(new))
        _behind_brake(stop, robot.start_of(new))
        np.testing.assert_allclose(robot.wait_at_rest(), GOAL, atol=0.01)
        outcome = 'status blocked (braked), replanning, then reached: a verified trajectory ' \
            'from the stop point once the brake ended, executed to the goal'
    else:
        assert state == 'stopped' and 'brake brings it to rest' in message, message
        np.testing.assert_allclose(robot.wait_at_rest(), stop.points[-1].positions, atol=1e-9)
        outcome = 'status blocked (braked), replanning, then stopped at the stop point'
    # What the arm did, cycle by cycle, from the drop on: no jump, never into the ball.
    check_executed(robot.controller.steps, model, since)
    assert not any(world.in_collision(s.positions) for s in robot.controller.steps
                   if s.time >= since)
    assert robot.refusals() == []
    FAULTS['a ball dropped across the rest of the path while the arm moves'] = outcome
    robot.markers = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
    time.sleep(0.3)


def test_a_replan_does_not_take_the_place_of_a_newer_goal(system):
    """Show a blocked goal's replan, queued after a newer goal came, leaves that goal in place.

    The re-check brakes a blocked trajectory before it queues the replan; a goal accepted
    meanwhile must still be planned and answered, the older goal not planned again.
    """
    planner, robot = system
    robot.wait_at_rest()
    older, _, _ = _reach(planner, robot, GOAL)
    node = planner.node
    with node._lock:
        blocked = node._snapshot(older, dict(zip(JOINTS, GOAL)), ())
    newer = _send_goal(planner, robot, START)
    _wait_state(planner, newer, 'accepted')
    assert not node._replan(blocked, ())
    with node._lock:
        assert node._pending is None or node._pending.seq == newer
    state, _, message = planner.final(newer)
    assert state == 'reached', message
    assert [s[0] for s in planner.statuses(older)].count('replanning') == 0
    robot.wait_at_rest()


def test_a_plan_to_make_again_after_a_newer_goal_came_is_answered(system):
    """Show a goal whose plan starts where the arm has left, a newer goal waiting, is answered.

    Its plan is not made again (the newer goal stands), and it says 'preempted' instead of
    going without a final status.
    """
    planner, robot = system
    robot.wait_at_rest()
    node = planner.node
    with node._lock:  # a goal of its own number, accepted before the newer one
        node._goal_seq += 1
        left = node._snapshot(node._goal_seq, dict(zip(JOINTS, GOAL)), ())
    newer = _send_goal(planner, robot, GOAL)
    _wait_state(planner, newer, 'accepted')
    node._plan_again(left)
    _, _, message = _wait_state(planner, left.seq, 'preempted', timeout=2.0)
    assert f'pre-empted by goal {newer}' in message, message
    state, _, message = planner.final(newer)
    assert state == 'reached', message
    robot.wait_at_rest()


def test_unchanged_obstacles_do_not_trigger_a_replan(system):
    """Show obstacles republished unchanged (20 Hz) during a trajectory cause no re-plan."""
    planner, robot = system
    robot.wait_at_rest()
    robot.markers = MarkerArray(markers=[_box_marker('still', 0, (0.0, -1.5, 0.0),
                                                     (0.2, 0.2, 1.0))])
    time.sleep(0.3)
    seq, trajectory, count = _reach(planner, robot, [-0.8, 0.4])
    _wait_state(planner, seq, 'succeeded')
    time.sleep(0.5)
    assert [s[0] for s in planner.statuses(seq)] == ['accepted', 'planning', 'reached',
                                                     'executing', 'succeeded']
    assert len(planner.trajectory.messages) == count


def test_new_goal_while_the_arm_moves_brakes_it_first(system, model, geometry):
    """Show a goal during an execution stops the arm along its motion, then goes on from there.

    The running execution is pre-empted; the new trajectory starts at the stop point behind
    the brake, and the arm reaches the new goal without a jump.
    """
    planner, robot = system
    robot.wait_at_rest()
    robot.markers = MarkerArray()
    time.sleep(0.2)
    _slow_motion(planner, 0.3)
    try:
        since = robot.now()
        first, trajectory, count = _reach(planner, robot, GOAL)
        _wait_state(planner, first, 'executing')
        time.sleep(0.5)
        second = _send_goal(planner, robot, START)
        state, _, message = planner.final(second)
    finally:
        _slow_motion(planner, 1.0)
    assert state == 'reached', message
    world = CollisionWorld(geometry, ())
    stop = _check_brake(planner, robot, model, count, world, since)
    preempted = _wait_state(planner, first, 'preempted')
    assert f'execution stopped along its motion for goal {second}' in preempted[2]
    assert planner.trajectory.wait_for(lambda m: len(m) >= count + 2, 5)
    new = planner.trajectory.messages[count + 1]
    check_trajectory(new, world, model, np.array(START), robot.start_of(new))
    _behind_brake(stop, robot.start_of(new))
    _wait_state(planner, second, 'succeeded', timeout=15)
    np.testing.assert_allclose(robot.wait_at_rest(), START, atol=0.01)
    check_executed(robot.controller.steps, model, since)
    assert robot.refusals() == []
    FAULTS['a new goal while the arm moves'] = \
        'the execution is pre-empted: a stop along the motion, then the new trajectory once the ' \
        'arm rests; the arm reaches the new goal without a jump'


def test_arm_that_stops_following_aborts_the_execution(system, model):
    """Show an arm that stalls while commanded to move gives 'aborted' (path_tolerance)."""
    planner, robot = system
    robot.wait_at_rest()
    seq, trajectory, count = _reach(planner, robot, GOAL)
    _wait_state(planner, seq, 'executing')
    with robot.lock:
        stalled = robot.controller.command.positions.copy()
    robot.stalled = stalled
    try:
        state, values, message = _wait_state(planner, seq, 'aborted', timeout=10)
    finally:
        robot.stalled = None
    assert 'beyond the path tolerance 0.1000' in message, message
    assert not any(s[0] == 'succeeded' for s in planner.statuses(seq))
    # Measured at rest, the stalled arm needs no brake: nothing more is published.
    time.sleep(0.3)
    extra = planner.trajectory.messages[count:]
    assert not extra, ([(len(m.points), m.points[0].time_from_start, m.points[0].positions,
                         m.points[0].velocities) for m in extra], planner.statuses(seq), stalled)
    robot.wait_at_rest()
    FAULTS['the arm stops following the command'] = f'execution aborted: {message}'


def test_new_robot_description_abandons_the_plan_in_flight(system):
    """Show a robot description during a plan abandons it; the next goal uses the new robot."""
    planner, robot = system
    here = robot.wait_at_rest()
    far = max((GOAL, START), key=lambda q: np.abs(np.subtract(q, here)).max())
    _slow(planner)
    try:
        seq = _send_goal(planner, robot, far)
        _wait_state(planner, seq, 'planning')
        robot.description.publish(String(data=URDF.replace('<robot name="two_link">',
                                                           '<robot name="two_link_b">')))
        state, values, message = planner.final(seq)
    finally:
        _fast(planner)
    assert state == 'preempted' and 'a new robot description arrived' in message
    planner.wait_idle()
    seq2 = _send_goal(planner, robot, far)
    state2, _, message2 = planner.final(seq2)
    assert state2 == 'reached', message2
    with planner.status.cond:
        last = planner.status.messages[-1]
    assert last.hardware_id == 'two_link_b'
    FAULTS['a new robot description while planning'] = \
        f'plan abandoned ({message}); the next goal reached with the new robot'
