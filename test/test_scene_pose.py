# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Scene files with goal_pose: read, refused when malformed, planned by the offline command."""

import json

import pytest

from conftest import config_path, PANDA_READY, PANDA_SHARE, PANDA_URDF, write_yaml
from workspace_pf_planner.cli import run
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.scene import load_scene


def pose_scene(tmp_path, **goal_pose):
    """Write a Panda scene whose goal is a pose of panda_hand_tcp; return its path."""
    document = {'version': 1, 'robot': {'urdf': PANDA_URDF, 'package_paths': [PANDA_SHARE]},
                'joints': [f'panda_joint{i}' for i in range(1, 8)],
                'start': {f'panda_joint{i}': v for i, v in enumerate(PANDA_READY, start=1)},
                'fixed': {'panda_finger_joint1': 0.04},
                'goal_pose': {'position': [0.45, 0.2, 0.45], 'orientation': [1.0, 0.0, 0.0, 0.0],
                              **goal_pose}}
    return write_yaml(tmp_path, document)


def test_goal_pose_is_read_with_its_defaults(tmp_path):
    """Show goal_pose is read, with the default tolerances and no joint goal."""
    scene = load_scene(pose_scene(tmp_path))
    assert scene.goal == {}
    assert scene.goal_pose.position == (0.45, 0.2, 0.45)
    assert scene.goal_pose.position_tolerance == 1e-3
    assert scene.goal_pose.orientation_tolerance == 0.01


@pytest.mark.parametrize('change, words', [
    ({'orientation': [0.0, 0.0, 0.0, 3.0]}, 'unit quaternion'),
    ({'frame': 'world'}, 'unknown keys'),
    ({'position': [0.1, 0.2]}, 'goal_pose.position'),
])
def test_malformed_goal_pose_is_an_input_error(tmp_path, change, words):
    """Show a malformed goal_pose is refused, saying what is wrong."""
    with pytest.raises(InputError, match=words):
        load_scene(pose_scene(tmp_path, **change))


def test_goal_and_goal_pose_together_are_refused(tmp_path):
    """Show a scene may not give both a joint goal and a pose goal."""
    document = {'start': {'a': 0.0}, 'goal': {'a': 1.0}, 'goal_pose': {'position': [0, 0, 1]}}
    with pytest.raises(InputError, match='not both'):
        load_scene(write_yaml(tmp_path, document))


def test_offline_command_reaches_a_pose_and_reports_its_errors(tmp_path):
    """Show the offline command plans a goal_pose and writes the pose errors."""
    output = tmp_path / 'result.json'
    code = run([pose_scene(tmp_path), '--params', config_path('panda.yaml'), '--output',
                str(output), '--quiet'])
    result = json.loads(output.read_text())
    assert code == 0, result['message']
    assert result['status'] == 'reached'
    assert result['goal_position_error'] <= 1e-3
    assert result['goal_orientation_error'] <= 0.01
