# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""End to end over real DDS: a goal that comes while the node takes its first cloud waits for it.

After an install the node's first cloud compiles the cloud kernels (seconds, while the
planning kernels are already loaded). The node runs here from a copy of the package whose
numba cache lacks only those kernels; the ball of the demo is sensed only as a cloud, and the
demo's goal (whose straight motion sweeps link2 through the ball) is sent right after the
first cloud. The plan must go around the ball, not through it as if the world were empty.
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, PointCloud2
from trajectory_msgs.msg import JointTrajectory

from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.processes import stop_process
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.spinning import SpinningThread

from ros_test_support import cloud_msg

REPO_ROOT = Path(__file__).resolve().parents[2]
URDF = REPO_ROOT / 'config' / 'two_link.urdf'
NODE = '/workspace_pf_planner'
JOINTS = ['joint1', 'joint2']
GOAL = [1.6, -0.6]
BALL = Obstacle('ball', 'sphere', pose_matrix([1.7, 1.0, 0.0]), radius=0.2)
WAIT = 240.0  # the node's start and a cold compile of the cloud kernels on a busy machine [s]

pytestmark = [pytest.mark.e2e, pytest.mark.slow]


def ball_cloud():
    """Return a PointCloud2 of 20k points on the ball's surface, in base_link."""
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(20000, 3))
    points = BALL.T_world_obstacle[:3, 3] + \
        BALL.radius * directions / np.linalg.norm(directions, axis=1)[:, None]
    return cloud_msg(points, frame_id='base_link')


def package_without_cloud_kernels(root: Path) -> Path:
    """Copy the package with its numba cache, less the cloud kernels'; return its parent."""
    source = REPO_ROOT / 'workspace_pf_planner'
    shutil.copytree(source, root / 'workspace_pf_planner', copy_function=shutil.copy2)
    cache = root / 'workspace_pf_planner' / 'kernels' / '__pycache__'
    removed = [p for p in cache.glob('voxels.*')] if cache.is_dir() else []
    for path in removed:
        path.unlink()
    return root


@pytest.fixture
def dds_domain(monkeypatch):
    """An isolated DDS domain on loopback (201..230, from the pid)."""
    monkeypatch.setenv('ROS_DOMAIN_ID', str(201 + os.getpid() % 30))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def test_goal_waits_for_the_first_cloud(dds_domain, tmp_path):
    """The demo's goal, sent as the first cloud is being taken, is planned around the ball."""
    root = package_without_cloud_kernels(tmp_path)
    log_path = tmp_path / 'node.log'
    log = open(log_path, 'w')
    env = dict(os.environ, PYTHONPATH=str(root))
    node = subprocess.Popen(
        [sys.executable, '-m', 'workspace_pf_planner.ros.node', '--ros-args',
         '--params-file', str(REPO_ROOT / 'config' / 'two_link.yaml'),
         '-p', f'urdf_path:={URDF}', '-p', 'publish_markers:=false'],
        cwd=tmp_path, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    client = rclpy.create_node('first_cloud_test', context=context)
    cond = threading.Condition()
    statuses, trajectories = [], []

    def add(bucket, msg):
        with cond:
            bucket.append(msg)
            cond.notify_all()
    client.create_subscription(DiagnosticStatus, f'{NODE}/status',
                               lambda m: add(statuses, m), 100)
    client.create_subscription(JointTrajectory, 'joint_trajectory',
                               lambda m: add(trajectories, m), 10)
    states = client.create_publisher(JointState, 'joint_states', 10)
    clouds = client.create_publisher(PointCloud2, 'pointcloud', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    goals = client.create_publisher(JointState, f'{NODE}/goal', 10)
    cloud = ball_cloud()
    streaming = []
    client.create_timer(0.02, lambda: states.publish(
        JointState(name=JOINTS, position=[0.0, 0.0], velocity=[0.0, 0.0])))
    client.create_timer(0.2, lambda: clouds.publish(cloud) if streaming else None)
    spinning = SpinningThread(context, [client])

    def final():
        return [conv.status_values(s) for s in statuses
                if conv.status_values(s)['state'] in ('reached', 'failed', 'rejected')]
    try:
        # The node is up with its planning kernels once it answers a goal (the start itself).
        deadline = time.monotonic() + WAIT
        while not final():
            goals.publish(JointState(name=JOINTS, position=[0.0, 0.0]))
            assert time.monotonic() < deadline and node.poll() is None, log_path.read_text()
            time.sleep(1.0)
        with cond:
            statuses.clear()
            trajectories.clear()
        streaming.append(True)
        time.sleep(0.5)  # a cloud or two are out; the node compiles the cloud kernels
        goals.publish(JointState(name=JOINTS, position=GOAL))
        with cond:
            assert cond.wait_for(final, WAIT), log_path.read_text()
            outcome = final()[0]
            sent = list(trajectories)
        assert outcome['state'] == 'reached', outcome
        model = RobotModel.from_urdf_file(str(URDF))
        truth = CollisionWorld(RobotGeometry(model), [BALL])
        positions = np.array([p.positions for p in sent[-1].points])
        dense = np.concatenate([a + (b - a) * np.linspace(0, 1, 20)[:, None]
                                for a, b in zip(positions[:-1], positions[1:])])
        assert truth.first_collision(dense) < 0, 'the plan passes through the sensed ball'
        # The goal came while the first cloud was in intake (else this test shows nothing).
        text = log_path.read_text()
        assert 'waiting for the first point cloud' in text, text
    finally:
        spinning.stop()
        client.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_process(node)
        log.close()
