# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The controller emulator node as its own process over real DDS: states, motion, refusals."""

import json
import os
from pathlib import Path
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from conftest import legacy_stop_messages
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.emulator.jtc_node import ControllerEmulator
from workspace_pf_planner.execution.interpolation import segment_state
from workspace_pf_planner.processes import stop_process
from workspace_pf_planner.ros.spinning import SpinningThread

pytestmark = [pytest.mark.e2e, pytest.mark.slow]

REPO_ROOT = Path(__file__).resolve().parent.parent.parent
JOINTS = ['shoulder', 'elbow']
START = [0.1, -0.2]
RATE = 200.0  # [Hz]
WAIT = 20.0  # longest wait for discovery or a message [s]


@pytest.fixture(scope='module')
def domain():
    """Use an isolated DDS domain on loopback for this module."""
    saved = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ['ROS_DOMAIN_ID'] = str(120 + os.getpid() % 80)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    yield
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


class Client:
    """The test's side of the graph: publishes trajectories, records states and refusals."""

    def __init__(self, context):
        """Create the node, its publisher and subscriptions, and spin it in a thread."""
        self.node = rclpy.create_node('jtc_client', context=context)
        self.trajectory = self.node.create_publisher(JointTrajectory, 'joint_trajectory', 10)
        self.cond = threading.Condition()
        self.states = []  # (receipt time [s], JointState)
        self.refusals = []
        self.accepted = []  # the decoded ~/accepted messages
        self.node.create_subscription(JointState, 'joint_states', self._on_state, 100)
        self.node.create_subscription(String, 'jtc_emulator/refusals', self._on_refusal, 10)
        self.node.create_subscription(String, 'jtc_emulator/accepted', self._on_accepted, 10)
        self.spinning = SpinningThread(context, [self.node])

    def _on_state(self, msg):
        with self.cond:
            self.states.append((time.monotonic(), msg))
            self.cond.notify_all()

    def _on_refusal(self, msg):
        with self.cond:
            self.refusals.append(msg.data)
            self.cond.notify_all()

    def _on_accepted(self, msg):
        with self.cond:
            self.accepted.append(json.loads(msg.data))
            self.cond.notify_all()

    def wait(self, predicate, timeout=WAIT):
        """Wait until ``predicate()`` holds; return whether it did."""
        with self.cond:
            return self.cond.wait_for(predicate, timeout)


@pytest.fixture(scope='module')
def client(domain):
    """Start the emulator as its own process and a client in this one."""
    env = dict(os.environ)
    env['PYTHONPATH'] = str(REPO_ROOT) + os.pathsep + env.get('PYTHONPATH', '')
    proc = subprocess.Popen(
        [sys.executable, '-m', 'workspace_pf_planner.emulator.jtc_node', '--ros-args',
         '-p', f'joints:={JOINTS}', '-p', f'initial_positions:={START}',
         '-p', f'state_rate:={RATE}'], env=env, start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    client = Client(context)
    try:
        assert client.wait(lambda: len(client.states) > 10), 'no joint_states from the emulator'
        assert client.wait(lambda: client.trajectory.get_subscription_count() > 0 and
                           client.node.count_publishers('jtc_emulator/refusals') > 0 and
                           client.node.count_publishers('jtc_emulator/accepted') > 0)
        yield client
    finally:
        client.spinning.stop()
        client.node.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_process(proc, timeout=5.0)


def test_states_at_rest_at_the_rate(client):
    """Publish stamped positions and velocities of the controller's joints at state_rate."""
    with client.cond:
        mark = len(client.states)
    time.sleep(1.0)
    with client.cond:
        recent = [m for _, m in client.states[mark:]]
    stamps = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in recent])
    assert 0.5 * RATE < len(recent) <= 1.2 * RATE
    assert np.median(np.diff(stamps)) == pytest.approx(1.0 / RATE, rel=0.2)
    assert recent[-1].name == JOINTS
    np.testing.assert_allclose(recent[-1].position, START)
    np.testing.assert_allclose(recent[-1].velocity, [0.0, 0.0])


def _cubic(goal, duration):
    """Return a one-point rest-to-rest message (a cubic in the controller)."""
    msg = JointTrajectory(joint_names=list(JOINTS))
    msg.points = [JointTrajectoryPoint(positions=list(goal), velocities=[0.0, 0.0],
                                       time_from_start=conv.seconds_to_duration(duration))]
    return msg


def test_follows_a_trajectory_as_the_controller_interpolates_it(client):
    """Follow the cubic from the start to the goal: every state lies on it, then holds."""
    goal, duration = np.array([0.9, 0.4]), 1.5
    with client.cond:
        mark, accepted = len(client.states), len(client.accepted)
    sent = client.node.get_clock().now().nanoseconds * 1e-9
    client.trajectory.publish(_cubic(goal, duration))
    assert client.wait(lambda: len(client.accepted) == accepted + 1)
    assert client.accepted[-1]['points'] == 1
    assert sent <= client.accepted[-1]['time'] < sent + WAIT
    assert client.wait(lambda: any(np.allclose(m.position, goal) for _, m in
                                   client.states[mark:]), duration + WAIT)
    time.sleep(0.2)
    with client.cond:
        moved = [m for _, m in client.states[mark:]]
    q = np.array([m.position for m in moved])
    v = np.array([m.velocity for m in moved])
    assert len({tuple(p) for p in q}) > 0.5 * RATE * duration  # many distinct states
    # Each state is the cubic at some time s: find s from joint 0, check joint 1 and velocity.
    s = np.linspace(0.0, duration, 20001)
    curve, speed, _ = segment_state(np.array(START), np.zeros(2), np.zeros(2), goal,
                                    np.zeros(2), np.zeros(2), duration, s[:, None], 3)
    for position, velocity in zip(q, v):
        k = int(np.argmin(np.abs(curve[:, 0] - position[0])))
        np.testing.assert_allclose(position, curve[k], atol=2e-4)
        np.testing.assert_allclose(velocity, speed[k], atol=5e-3)
    np.testing.assert_allclose(q[-1], goal)
    np.testing.assert_allclose(v[-1], [0.0, 0.0])


def test_the_old_stops_show_on_refusals_and_the_arm_drives_on(client):
    """Refuse the node's old empty stop and hold stamped now; the motion continues."""
    goal = np.array(START)
    client.trajectory.publish(_cubic(goal, 2.0))
    time.sleep(0.5)
    with client.cond:
        before = client.states[-1][1].position
        mark, accepted = len(client.refusals), len(client.accepted)
    now = client.node.get_clock().now().to_msg()
    empty, hold = legacy_stop_messages(JOINTS, before, now)
    client.trajectory.publish(empty)
    client.trajectory.publish(hold)
    assert client.wait(lambda: len(client.refusals) >= mark + 2)
    assert len(client.accepted) == accepted  # neither stop was accepted
    stamp = now.sec + now.nanosec * 1e-9
    assert client.refusals[mark:] == [
        'Empty trajectory received.',
        f'Received trajectory with non-zero start time ({stamp:f}) that ends in the past '
        f'({stamp:f})']
    assert client.wait(lambda: np.allclose(client.states[-1][1].position, goal), WAIT)


def test_in_process_node_records_its_history(domain):
    """Run the node in a test's own context and read what it commanded and refused."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        emulator = ControllerEmulator(['j'], [0.0], context=context, node_name='jtc_local',
                                      parameter_overrides=[])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(emulator)
        publisher = emulator.create_publisher(JointTrajectory, 'joint_trajectory', 10)
        executor.spin_once(timeout_sec=0.1)
        msg = JointTrajectory(joint_names=['j'], points=[JointTrajectoryPoint(
            positions=[0.5], time_from_start=conv.seconds_to_duration(0.2))])
        publisher.publish(msg)
        publisher.publish(JointTrajectory(joint_names=['j']))
        deadline = time.monotonic() + WAIT
        while time.monotonic() < deadline and not (
                emulator.controller.refusals and emulator.controller.steps
                and emulator.controller.command.positions[0] == 0.5):
            executor.spin_once(timeout_sec=0.05)
        assert [r.reason for r in emulator.controller.refusals] == \
            ['Empty trajectory received.']
        assert len(emulator.controller.accepted) == 1
        positions = [s.positions[0] for s in emulator.controller.steps]
        assert positions[-1] == 0.5
        assert 0.0 < np.median([p for p in positions if 0.0 < p < 0.5]) < 0.5
        executor.shutdown()
        emulator.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_late_taken_trajectory_runs_from_its_sending(domain):
    """Starve the node's executor after a message is sent: the arm follows it from its sending.

    A real-time controller takes a message within a cycle; this process may take it late. Its
    states then say where the arm was at their stamps on the trajectory started when sent.
    """
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        # In a namespace of its own: the module's emulator process shares the domain.
        emulator = ControllerEmulator(['j'], [0.0], context=context, node_name='jtc_starved',
                                      namespace='starved', parameter_overrides=[])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(emulator)
        states = []
        emulator.create_subscription(JointState, 'joint_states', states.append, 1000)
        publisher = emulator.create_publisher(JointTrajectory, 'joint_trajectory', 10)
        deadline = time.monotonic() + WAIT
        while time.monotonic() < deadline and len(states) < 5:
            executor.spin_once(timeout_sec=0.05)
        goal, duration, stall = 0.5, 1.0, 0.3
        msg = JointTrajectory(joint_names=['j'], points=[JointTrajectoryPoint(
            positions=[goal], velocities=[0.0], time_from_start=conv.seconds_to_duration(
                duration))])
        sent = emulator.now_seconds()
        publisher.publish(msg)
        time.sleep(stall)  # the executor does not run: the message waits, the cycles too
        end = time.monotonic() + duration + 0.5
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
        [(arrival, _)] = emulator.controller.accepted
        assert sent <= arrival < sent + 0.05
        stamps = np.array([s.header.stamp.sec + s.header.stamp.nanosec * 1e-9 for s in states])
        assert np.all(np.diff(stamps) > 0.0)
        after = stamps > sent + stall + 0.05  # past the stall's first cycles
        moving = after & (stamps < arrival + duration)
        assert moving.sum() > 20
        elapsed = stamps[moving] - arrival
        expected, _, _ = segment_state(0.0, 0.0, 0.0, goal, 0.0, 0.0, duration, elapsed, 3)
        measured = np.array([s.position[0] for s in states])[moving]
        # A state stamped before its cycle's end holds the command for that end: up to one
        # period of motion (the cubic's peak speed is 1.5 goal / duration) ahead of its stamp.
        ahead = 1.5 * goal / duration * emulator.controller.update_period
        np.testing.assert_allclose(measured, expected, atol=2e-3 + ahead)
        executor.shutdown()
        emulator.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_the_kept_steps_are_bounded(domain):
    """Keep about ``keep_seconds`` of command steps, however long the node runs."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        emulator = ControllerEmulator(['j'], [0.0], context=context, node_name='jtc_bounded',
                                      namespace='bounded', keep_seconds=0.1,
                                      parameter_overrides=[])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(emulator)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
        kept = 25  # 0.1 s at the default 250 Hz
        assert kept <= len(emulator.controller.steps) <= 2 * kept
        times = [s.time for s in emulator.controller.steps]
        assert times == sorted(times) and times[-1] - times[0] < 0.25
        executor.shutdown()
        emulator.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
