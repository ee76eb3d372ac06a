# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The demo's pose variant: its target, and ``demo --robot panda --pose`` run to the end."""

import os
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import PANDA_SHARE, PANDA_URDF
from ros_test_support import isolated_domain, REPO_ROOT
from workspace_pf_planner.demo import pose_target, POSE_POSITIONS
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.scene import load_scene, resolve_problem

DEMO_TIMEOUT = 150.0  # [s], the demo's own; the node's first plan may wait for the compiler


def test_pose_target_is_the_tool_beyond_the_post():
    """Show the Panda's demo pose: panda_hand_tcp, the goal's orientation, POSE_POSITIONS."""
    scene = load_scene(str(REPO_ROOT / 'config' / 'panda_scene.yaml'))
    problem = resolve_problem(scene, RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE]))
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
