# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Injected faults: stale state, long plans, pre-emption, moved obstacles, a new robot.

The PlannerNode runs in this process on its own executor thread; a client node in the same
context publishes joint states, obstacles, goals and robot descriptions over Fast DDS
(loopback, this module's domain), as a robot would. What the node publishes is recorded.
"""

import collections
import threading
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from robustness_support import check_trajectory, init_context, InProcessNode, record_counts
from robustness_support import TWO_LINK_URDF
from workspace_pf_planner import ros_conversions as conv
from workspace_pf_planner.geometry import CollisionWorld, Obstacle, RobotGeometry
from workspace_pf_planner.robot_model import RobotModel

URDF = TWO_LINK_URDF.read_text()
JOINTS = ['joint1', 'joint2']
START = [0.0, 0.0]
GOAL = [1.6, -0.6]
FAULTS = collections.OrderedDict()  # fault -> what the node did, for ROBUSTNESS.md


@pytest.fixture(scope='module', autouse=True)
def faults():
    """Write the injected faults and outcomes (for ROBUSTNESS.md), at the end."""
    yield FAULTS
    record_counts('test_robustness_faults', dict(FAULTS))


class Robot:
    """The client side: publishes joint states (100 Hz) and obstacles (20 Hz) over DDS."""

    def __init__(self, context):
        """Create the client node and its timers."""
        self.node = rclpy.create_node('fault_injector', context=context)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.description = self.node.create_publisher(String, 'robot_description', latched)
        self.joint_states = self.node.create_publisher(JointState, 'joint_states', 10)
        self.obstacles = self.node.create_publisher(MarkerArray, 'obstacles', 10)
        self.goal = self.node.create_publisher(JointState, 'workspace_pf_planner/goal', 10)
        self.state = list(START)
        self.markers = MarkerArray()
        self.sent = 0
        self.node.create_timer(0.01, self._tick)

    def _tick(self):
        if self.state is not None:
            self.joint_states.publish(JointState(name=JOINTS, position=list(self.state)))
            self.sent += 1
            if self.sent % 5 == 0:
                self.obstacles.publish(self.markers)


@pytest.fixture(scope='module')
def system():
    """The planner node and the client node, both spinning on one executor thread."""
    context = init_context()
    planner = InProcessNode(context, robot_description=URDF, joint_state_timeout=0.5,
                            time_limit=2.0, publish_markers=True)
    robot = Robot(context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(planner.node)
    executor.add_node(robot.node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while planner.node.count_publishers('joint_states') == 0 or \
            robot.goal.get_subscription_count() == 0 or \
            planner.node._counts['joint_states_received'] == 0:
        assert time.monotonic() < deadline, 'the nodes did not discover each other'
        time.sleep(0.05)
    yield planner, robot
    executor.shutdown()
    robot.node.destroy_node()
    planner.destroy()
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope='module')
def model():
    """The two-link model, read independently of the node."""
    return RobotModel.from_urdf_file(str(TWO_LINK_URDF))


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
    robot.state = None
    time.sleep(0.8)
    seq = _send_goal(planner, robot, GOAL)
    state, values, message = planner.final(seq)
    robot.state = list(START)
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
        state, values, message = planner.final(seq, timeout=15)
        received = planner.node._counts['joint_states_received'] - before
        elapsed = time.monotonic() - t0
    finally:
        _fast(planner)
    assert state == 'failed' and values['status'] == 'timeout', message
    assert elapsed > 1.5 and received >= 0.7 * 100 * elapsed, (received, elapsed)
    FAULTS['a 2 s plan (timeout) while joint states arrive at 100 Hz'] = \
        f'{received} joint states taken in {elapsed:.2f} s of planning ' \
        f'({received / elapsed:.0f} Hz); goal failed: timeout'


def test_new_goal_preempts_the_running_plan(system, model):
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
    world = CollisionWorld(RobotGeometry(model), ())
    check_trajectory(planner.trajectory.messages[-1], world, model, np.array([-0.8, 0.4]))
    assert len(planner.trajectory.messages) == published + 1  # nothing from the first goal
    FAULTS['a new goal while a plan runs'] = f'first goal: {message}; second: reached'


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
    assert planner.trajectory.wait_for(lambda m: len(m) > published, 5)
    return seq, planner.trajectory.messages[-1], published + 1


def _tip(model, q):
    T = model.link_pose_array(np.asarray(q, dtype=float))
    return T[model.link_index('tool_link'), :3, 3]


def test_obstacle_on_the_goal_after_publication_stops_the_robot(system, model):
    """Show a box dropped on the rest of a trajectory gives a hold trajectory and 'stopped'."""
    planner, robot = system
    robot.markers = MarkerArray()
    time.sleep(0.2)
    seq, trajectory, count = _reach(planner, robot, GOAL)
    tip = _tip(model, GOAL)
    robot.markers = MarkerArray(markers=[_box_marker('moved', 0, tip, (0.3, 0.3, 1.0))])
    _, _, blocked = _wait_state(planner, seq, 'blocked', timeout=5)
    state, values, message = _after_blocked(planner, seq)
    assert 'collide with the rest of its trajectory' in blocked
    assert state == 'stopped' and values['status'] == 'goal_in_collision', message
    assert 'holding the current position' in message
    assert planner.trajectory.wait_for(lambda m: len(m) >= count + 1, 5)
    hold = planner.trajectory.messages[count]
    assert len(hold.points) == 1 and list(hold.joint_names) == JOINTS
    np.testing.assert_allclose(hold.points[0].positions, START, atol=1e-9)
    assert list(hold.points[0].velocities) == [0.0, 0.0]
    FAULTS['a box dropped on the goal after the trajectory was published'] = \
        'status blocked, then stopped: one-point hold trajectory at the current state'
    robot.markers = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
    time.sleep(0.3)


def test_obstacle_change_without_a_fresh_state_stops_with_an_empty_trajectory(system, model):
    """Show a blocked trajectory is not replanned from a stale state: empty trajectory, stop."""
    planner, robot = system
    robot.markers = MarkerArray()
    time.sleep(0.2)
    seq, trajectory, count = _reach(planner, robot, GOAL)
    robot.state = None  # the joint states stop (joint_state_timeout is 0.5 s)
    time.sleep(0.8)
    tip = _tip(model, GOAL)
    robot.obstacles.publish(MarkerArray(markers=[_box_marker('moved', 0, tip, (0.3, 0.3, 1.0))]))
    try:
        state, values, message = _wait_state(planner, seq, 'stopped', timeout=5)
        assert values['status'] == 'stale_joint_state', message
        assert 'collide with the rest of its trajectory' in message
        assert 'cannot be replanned' in message and 's old' in message
        assert planner.trajectory.wait_for(lambda m: len(m) >= count + 1, 5)
        stop = planner.trajectory.messages[count]
        assert len(stop.points) == 0 and list(stop.joint_names) == JOINTS
        assert not any(s[0] == 'replanning' for s in planner.statuses(seq))
    finally:
        robot.state = list(START)
        robot.markers = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
        time.sleep(0.5)
    FAULTS['a box dropped on the goal after the joint states stopped'] = \
        'status stopped (stale_joint_state): empty trajectory, no replan'


def test_obstacle_across_the_path_after_publication_replans(system, model):
    """Show a ball dropped mid-path gives a replanned, verified trajectory from the state."""
    planner, robot = system
    seq, trajectory, count = _reach(planner, robot, GOAL)
    q = np.array([list(p.positions) for p in trajectory.points])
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
    assert planner.trajectory.wait_for(lambda m: len(m) > count, 5)
    new = planner.trajectory.messages[count]
    obstacle = Obstacle('ball', 'sphere', conv.pose_to_matrix(ball.pose), radius=0.1)
    world = CollisionWorld(RobotGeometry(model), [obstacle])
    if state == 'reached':
        assert values.get('replanned') == 'true' and 'replanned' in message
        check_trajectory(new, world, model, np.array(GOAL))
        np.testing.assert_allclose(new.points[0].positions, START, atol=1e-9)
        outcome = 'status blocked, replanning, then reached: new verified trajectory'
    else:
        assert len(new.points) == 1
        outcome = 'status blocked, replanning, then stopped: hold trajectory'
    FAULTS['a ball dropped across the rest of the path after publication'] = outcome
    robot.markers = MarkerArray(markers=[Marker(action=Marker.DELETEALL)])
    time.sleep(0.3)


def test_unchanged_obstacles_do_not_trigger_a_replan(system):
    """Show obstacles republished unchanged (20 Hz) during a trajectory cause no re-plan."""
    planner, robot = system
    robot.markers = MarkerArray(markers=[_box_marker('still', 0, (0.0, -1.5, 0.0),
                                                     (0.2, 0.2, 1.0))])
    time.sleep(0.3)
    seq, trajectory, count = _reach(planner, robot, GOAL)
    time.sleep(1.0)
    assert [s[0] for s in planner.statuses(seq)] == ['accepted', 'planning', 'reached']
    assert len(planner.trajectory.messages) == count


def test_new_robot_description_abandons_the_plan_in_flight(system):
    """Show a robot description during a plan abandons it; the next goal uses the new robot."""
    planner, robot = system
    _slow(planner)
    try:
        seq = _send_goal(planner, robot, GOAL)
        _wait_state(planner, seq, 'planning')
        robot.description.publish(String(data=URDF.replace('<robot name="two_link">',
                                                           '<robot name="two_link_b">')))
        state, values, message = planner.final(seq)
    finally:
        _fast(planner)
    assert state == 'preempted' and 'a new robot description arrived' in message
    planner.wait_idle()
    seq2 = _send_goal(planner, robot, GOAL)
    state2, _, message2 = planner.final(seq2)
    assert state2 == 'reached', message2
    with planner.status.cond:
        last = planner.status.messages[-1]
    assert last.hardware_id == 'two_link_b'
    FAULTS['a new robot description while planning'] = \
        f'plan abandoned ({message}); the next goal reached with the new robot'
