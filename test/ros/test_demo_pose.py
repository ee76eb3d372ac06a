# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The demo's pose variant: its target, and ``demo --robot panda --pose`` run to the end."""

import os
import re
import subprocess
import sys

import fcl
import numpy as np
import pytest

from conftest import PANDA_SHARE, PANDA_URDF
from ros_test_support import isolated_domain, REPO_ROOT
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.demo import pose_target, POSE_POSITIONS
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.planning.pose_goal import matrix_quaternion, quaternion_matrix
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.scene import load_scene, resolve_problem

DEMO_TIMEOUT = 150.0  # [s], the demo's own; the node's first plan may wait for the compiler
HAND = ('panda_hand', 'panda_leftfinger', 'panda_rightfinger')


def panda_problem():
    """Return the demo's Panda problem (config/panda_scene.yaml)."""
    scene = load_scene(str(REPO_ROOT / 'config' / 'panda_scene.yaml'))
    return resolve_problem(scene, RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE]))


def test_pose_target_is_the_tool_beyond_the_post():
    """Show the Panda's demo pose: panda_hand_tcp, the goal's orientation, POSE_POSITIONS."""
    problem = panda_problem()
    model = problem.model
    target = pose_target(model, REPO_ROOT / 'config' / 'panda.yaml', problem.goal,
                         POSE_POSITIONS['panda'])
    assert target.link == 'panda_hand_tcp'
    T_goal = model.link_pose_array(problem.goal)[model.link_index(target.link)]
    np.testing.assert_allclose(target.T_world_link[:3, :3], T_goal[:3, :3], atol=1e-12)
    np.testing.assert_allclose(target.T_world_link[:3, 3], POSE_POSITIONS['panda'])
    msg = target.message('panda_link0')
    assert msg.header.frame_id == 'panda_link0'
    np.testing.assert_allclose(conv.pose_to_matrix(msg.pose), target.T_world_link, atol=1e-9)
    # Beyond the post (x 0.55..0.65) as seen from the start's tool, on the other side of y=0.
    T_start = model.link_pose_array(problem.start)[model.link_index(target.link)]
    assert T_start[1, 3] < -0.05 < 0.05 < target.T_world_link[1, 3]


def test_the_hands_straight_way_to_the_demo_pose_hits_the_post():
    """Show the hand alone, moved straight from its start pose to the target, hits the post.

    Position along the line, orientation by slerp, exact meshes: the field must find another
    way.
    """
    problem = panda_problem()
    model = problem.model
    target = pose_target(model, REPO_ROOT / 'config' / 'panda.yaml', problem.goal,
                         POSE_POSITIONS['panda'])
    geometry = RobotGeometry(model, self_collision=False)
    T_links = geometry.pose(problem.start)
    T_start = T_links[model.link_index(target.link)]
    hand = [(e.exact, np.linalg.inv(T_start) @ T_links[e.link] @ e.T_link_geometry)
            for e in geometry.elements if model.link_names[e.link] in HAND]
    post = next(o for o in problem.obstacles if o.name == 'post')
    T = post.T_world_obstacle
    post_object = fcl.CollisionObject(fcl.Box(*post.size), fcl.Transform(T[:3, :3], T[:3, 3]))
    q_a = matrix_quaternion(T_start[:3, :3])
    q_b = matrix_quaternion(target.T_world_link[:3, :3])
    q_b = q_b if np.dot(q_a, q_b) >= 0 else -q_b
    hits = []
    for s in np.linspace(0.0, 1.0, 101):
        q = (1 - s) * q_a + s * q_b
        T_tool = np.eye(4)
        T_tool[:3, :3] = quaternion_matrix(q / np.linalg.norm(q))
        T_tool[:3, 3] = (1 - s) * T_start[:3, 3] + s * target.T_world_link[:3, 3]
        for obj, T_tool_element in hand:
            W = T_tool @ T_tool_element
            obj.setTransform(fcl.Transform(W[:3, :3], W[:3, 3]))
        hits.append(any(fcl.collide(obj, post_object, fcl.CollisionRequest(),
                                    fcl.CollisionResult()) for obj, _ in hand))
    assert not hits[0] and not hits[-1] and any(hits)


@pytest.mark.e2e
@pytest.mark.slow
def test_demo_sends_a_pose_goal_and_the_arm_reaches_it(tmp_path):
    """Show ``demo --robot panda --pose`` exits 0 with the pose errors within tolerance."""
    output = tmp_path / 'pose.png'
    env = dict(os.environ, PYTHONPATH=str(REPO_ROOT))
    with isolated_domain():
        env.update({k: os.environ[k] for k in ('ROS_DOMAIN_ID',
                                               'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    proc = subprocess.run(
        [sys.executable, '-m', 'workspace_pf_planner.demo', '--robot', 'panda', '--pose',
         '--timeout', str(DEMO_TIMEOUT), '--output', str(output)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=DEMO_TIMEOUT + 60)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text
    assert 'robot reached the pose' in text
    assert 'refused 0 trajectories' in text
    errors = re.search(r'pose errors: position ([0-9.]+) mm .* orientation ([0-9.]+) rad', text)
    assert errors, text
    assert float(errors.group(1)) <= 1.0 and float(errors.group(2)) <= 0.01
    assert re.search(r'panda_hand_tcp target: position \[0\.62, 0\.3, 0\.3\]', text)
    assert output.is_file() and (tmp_path / 'pose_joints.png').is_file()
