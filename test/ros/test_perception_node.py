# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""End to end over real DDS: point clouds and held objects taken by the node as its own process.

The node (``python -m workspace_pf_planner.ros.node``, the two-link arm) gets a world frame and
a static camera frame; the test process publishes joint states, a real PointCloud2 of the
demo's ball seen by that camera, malformed clouds, held objects and goals, and checks what the
node publishes. The tests run in order against one node process.
"""

import os
from pathlib import Path
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
from rcl_interfaces.msg import Log
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, PointCloud2
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from workspace_pf_planner.collision.attached import attach, AttachedObject
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.perception.frames import invert, pose_from_values
from workspace_pf_planner.processes import stop_process
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.spinning import SpinningThread

from ros_test_support import cloud_msg

REPO_ROOT = Path(__file__).resolve().parents[2]
URDF = REPO_ROOT / 'config' / 'two_link.urdf'
NODE = '/workspace_pf_planner'
WAIT = 120.0  # longest wait for one expected message [s]: a loaded machine, a first plan
START_WAIT = 240.0  # the node's start, its compiled kernels loaded (or compiled) [s]
JOINTS = ['joint1', 'joint2']
START = [0.0, 0.0]
GOAL = [1.6, -0.6]  # the demo's goal: the straight motion sweeps link2 through the ball
# The ball of config/demo_scene.yaml, in the planning frame; sensed only as a cloud.
BALL = Obstacle('ball', 'sphere', pose_matrix([1.7, 1.0, 0.0]), radius=0.2)
# Where a 0.5 m rod held by the tool passes through the ball; the bare arm is 0.25 m clear.
ROD_GOAL = [-0.25, 1.3]
ROD_POSE = pose_matrix([0.45, 0.0, 0.0])
ROD_SIZE = (0.5, 0.06, 0.06)
HELD_GOAL = [-0.3, 0.0]
WORLD_TO_PLANNING = [1.0, 0.5, 0.0, 0.0, 0.0, 0.3826834, 0.9238795]  # 45 degrees about z
CAMERA = 'camera_link world 1.5 1.5 2.0 0 0 0 1'

pytestmark = [pytest.mark.e2e, pytest.mark.slow]


@pytest.fixture(scope='module')
def dds_domain():
    """An isolated DDS domain on loopback for this module (101..200, from the pid)."""
    saved = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ['ROS_DOMAIN_ID'] = str(101 + (os.getpid() + 37) % 100)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    yield int(os.environ['ROS_DOMAIN_ID'])
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture(scope='module')
def node_process(dds_domain, tmp_path_factory):
    """The planner node, its own process, with a world frame and a static camera frame."""
    log_path = tmp_path_factory.mktemp('perception_node') / 'planner_node.log'
    log = open(log_path, 'w')
    command = [sys.executable, '-m', 'workspace_pf_planner.ros.node', '--ros-args',
               '--params-file', str(REPO_ROOT / 'config' / 'two_link.yaml'),
               '-p', f'urdf_path:={URDF}', '-p', 'joint_state_timeout:=0.0',
               '-p', 'world_frame:=world',
               '-p', f'world_to_planning_frame:={WORLD_TO_PLANNING!r}',
               '-p', f'static_frames:=["{CAMERA}"]', '-p', 'pointcloud_max_points:=100000',
               '-p', 'recheck_interval:=0.0']
    proc = subprocess.Popen(command, cwd=REPO_ROOT, env=dict(
        os.environ, PYTHONPATH=str(REPO_ROOT), RCUTILS_LOGGING_BUFFERED_STREAM='1'),
        stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    yield proc
    stop_process(proc)
    log.close()


class Client:
    """The test's side of the graph: joint states, clouds, held objects, goals; what comes back."""

    def __init__(self, context):
        self.node = rclpy.create_node('perception_node_test', context=context)
        n = self.node
        best_effort = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        rosout = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.joint_states = n.create_publisher(JointState, 'joint_states', 10)
        self.cloud = n.create_publisher(PointCloud2, 'pointcloud', best_effort)
        self.attached = n.create_publisher(MarkerArray, 'attached_objects', 10)
        self.goal = n.create_publisher(JointState, f'{NODE}/goal', 10)
        self.cond = threading.Condition()
        self.statuses, self.trajectories, self.logs, self.markers = [], [], [], []
        n.create_subscription(DiagnosticStatus, f'{NODE}/status',
                              lambda m: self._add(self.statuses, m), 10)
        n.create_subscription(JointTrajectory, 'joint_trajectory',
                              lambda m: self._add(self.trajectories, m), 10)
        n.create_subscription(Log, '/rosout', lambda m: self._add(self.logs, m)
                              if m.name == 'workspace_pf_planner' else None, rosout)
        n.create_subscription(MarkerArray, f'{NODE}/markers',
                              lambda m: self._add(self.markers, m), 10)
        n.create_timer(0.05, lambda: self.joint_states.publish(
            JointState(name=JOINTS, position=START)))
        self.spinning = SpinningThread(context, [n])

    def _add(self, bucket, msg):
        with self.cond:
            bucket.append(msg)
            self.cond.notify_all()

    def wait(self, predicate, what, timeout=WAIT, fail=True):
        """Wait until ``predicate()`` (called under the lock) holds; fail naming ``what``."""
        with self.cond:
            if not self.cond.wait_for(predicate, timeout):
                if fail:
                    pytest.fail(f'timed out after {timeout} s waiting for {what}')
                return False
        return True

    def plan(self, goal, timeout=WAIT, fail=True):
        """Send a goal; return its (accepted values, final state, final values, message).

        None when ``fail`` is False and no final status came within ``timeout`` [s].
        """
        with self.cond:
            mark = len(self.statuses)
        self.goal.publish(JointState(name=JOINTS, position=list(goal)))

        def of_goal():
            values = [conv.status_values(s) for s in self.statuses[mark:]]
            accepted = [v for v in values if v['state'] in ('accepted', 'rejected')]
            if not accepted:
                return None
            seq = accepted[0]['goal_id']
            finals = [(v, s.message) for v, s in zip(values, self.statuses[mark:])
                      if v['goal_id'] == seq and v['state'] in ('reached', 'failed',
                                                                'rejected')]
            return (accepted[0], finals[0]) if finals else None
        if not self.wait(lambda: of_goal() is not None, f'the final status of goal {goal}',
                         timeout, fail):
            return None
        with self.cond:
            accepted, (final, message) = of_goal()
        return accepted, final['state'], final, message

    def close(self):
        """Stop spinning and destroy the node."""
        self.spinning.stop()
        self.node.destroy_node()


@pytest.fixture(scope='module')
def client(node_process):
    """The test's node on a context of its own, once the planner node plans goals."""
    context = rclpy.Context()
    rclpy.init(context=context)
    c = Client(context)
    deadline = time.monotonic() + START_WAIT
    message = 'no status'
    while True:  # goals are lost before discovery, refused before the robot and a state
        assert node_process.poll() is None, 'the planner node exited'
        outcome = c.plan(START, timeout=5.0, fail=False)
        if outcome is not None and outcome[1] == 'reached':
            break
        message = message if outcome is None else outcome[3]
        assert time.monotonic() < deadline, f'the node never planned: {message}'
        time.sleep(1.0)
    yield c
    c.close()
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope='module')
def model():
    """Return the two-link arm."""
    return RobotModel.from_urdf_file(str(URDF))


def ball_in_camera(count=20000, seed=0):
    """Return points on the ball's surface (2 mm noise) in the camera frame, and T_camera_planning.

    The node knows the planning frame's pose in the world and the camera's in the world.
    """
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    p_planning = BALL.T_world_obstacle[:3, 3] + BALL.radius * directions + rng.normal(
        0.0, 0.002, (count, 3))
    T_world_planning = pose_from_values(WORLD_TO_PLANNING, 'world_to_planning_frame')
    words = CAMERA.split()
    T_world_camera = pose_from_values([float(w) for w in words[2:]], 'camera')
    T_camera_planning = invert(T_world_camera) @ T_world_planning
    return p_planning @ T_camera_planning[:3, :3].T + T_camera_planning[:3, 3]


def send_cloud(client, msg, counter, expected):
    """Publish ``msg`` (best effort: again until the node counts it in ``counter``)."""
    deadline = time.monotonic() + WAIT
    while True:
        client.cloud.publish(msg)
        time.sleep(0.5)
        accepted, *_ = client.plan(START)
        if int(accepted.get(counter, '0')) >= expected:
            return accepted
        assert time.monotonic() < deadline, f'the node did not count {counter}: {accepted}'


def free_motion(world, trajectory, samples=20):
    """Return whether every straight move between a trajectory's points misses ``world``."""
    positions = np.array([p.positions for p in trajectory.points])
    return all(world.first_collision(a + (b - a) * np.linspace(0, 1, samples)[:, None]) < 0
               for a, b in zip(positions[:-1], positions[1:]))


def test_a_cloud_in_a_camera_frame_is_avoided_and_the_plan_misses_the_exact_ball(client, model):
    """The straight motion hits the ball; the plan around its cloud misses the exact ball."""
    truth = CollisionWorld(RobotGeometry(model), [BALL])
    straight = np.array(START) + (np.array(GOAL) - START) * np.linspace(0, 1, 50)[:, None]
    assert truth.first_collision(straight) >= 0, 'the straight motion must hit the ball'
    accepted = send_cloud(client, cloud_msg(ball_in_camera()), 'clouds_received', 1)
    assert int(accepted['cloud_boxes']) > 0 and accepted['clouds_refused'] == '0', accepted
    with client.cond:
        sent = len(client.trajectories)
    accepted, state, final, message = client.plan(GOAL)
    assert state == 'reached', message
    assert int(accepted['cloud_boxes']) > 0
    client.wait(lambda: len(client.trajectories) > sent, 'the trajectory')
    with client.cond:
        trajectory = client.trajectories[-1]
    np.testing.assert_allclose(trajectory.points[-1].positions, GOAL, atol=0.011)
    assert free_motion(truth, trajectory), 'the plan collides with the exact ball'
    client.wait(lambda: any(m.ns == 'pointcloud' and m.type == Marker.CUBE_LIST and m.points
                            for a in client.markers for m in a.markers),
                'the filtered cloud on ~/markers')


def test_a_malformed_cloud_is_refused_with_its_reason_and_the_node_plans_on(client, model):
    """A cloud without z is refused (log and status say why); the ball's layer stays."""
    before, *_ = client.plan(START)
    accepted = send_cloud(client, cloud_msg(ball_in_camera(100), fields='xy'),
                          'clouds_refused', 1)
    assert "no field ['z']" in accepted['pointcloud_refusal'], accepted
    client.wait(lambda: any('pointcloud refused' in m.msg and "no field ['z']" in m.msg
                            for m in client.logs), 'the refusal in the log')
    too_many = send_cloud(client, cloud_msg(np.zeros((100001, 3))), 'clouds_refused', 2)
    assert '100001' in too_many['pointcloud_refusal'], too_many
    layer = send_cloud(client, cloud_msg(ball_in_camera(10), frame_id='nowhere'),
                       'clouds_refused', 3)
    assert layer['cloud_boxes'] == before['cloud_boxes'], 'a refused cloud replaced the layer'
    _, state, _, message = client.plan(HELD_GOAL)
    assert state == 'reached', message
    with client.cond:
        trajectory = client.trajectories[-1]
    assert free_motion(CollisionWorld(RobotGeometry(model), [BALL]), trajectory)
    assert any("unknown frame 'nowhere'" in m.msg for m in client.logs)


def test_a_held_rod_is_checked_and_detaching_it_frees_the_goal(client, model):
    """A rod held by the tool puts the goal in the ball's cloud; detached, the goal is reached."""
    rod = Marker(ns='held', id=1, type=Marker.CUBE, action=Marker.ADD)
    rod.header.frame_id = 'tool_link'
    rod.pose.position.x = float(ROD_POSE[0, 3])
    rod.pose.orientation.w = 1.0
    rod.scale.x, rod.scale.y, rod.scale.z = ROD_SIZE
    client.attached.publish(MarkerArray(markers=[rod]))
    client.wait(lambda: any(m.ns == 'attached_objects' for a in client.markers
                            for m in a.markers), 'the held rod on ~/markers')
    accepted, state, final, message = client.plan(ROD_GOAL)
    assert accepted['attached_objects'] == '1', accepted
    assert state == 'failed' and final['status'] == 'goal_in_collision', message
    # A move holding the rod: the arm and the rod stay free of the exact ball.
    held = attach(model, [AttachedObject(Obstacle('held/1', 'box', ROD_POSE, size=ROD_SIZE),
                                         'tool_link', ())])
    _, state, _, message = client.plan(HELD_GOAL, timeout=2 * WAIT)
    assert state == 'reached', message
    with client.cond:
        trajectory = client.trajectories[-1]
    assert free_motion(CollisionWorld(RobotGeometry(held), [BALL]), trajectory), \
        'the held rod hits the exact ball'
    rod.action = Marker.DELETE
    client.attached.publish(MarkerArray(markers=[rod]))
    deadline = time.monotonic() + WAIT
    while True:
        accepted, state, _, message = client.plan(ROD_GOAL, timeout=2 * WAIT)
        if accepted['attached_objects'] == '0':
            break
        assert time.monotonic() < deadline, 'the rod was never detached'
    assert state == 'reached', message
