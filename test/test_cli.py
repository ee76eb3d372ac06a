# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of cli: exit codes, the plan result file, error messages and --plot pictures."""

import json

import numpy as np
import pytest
import trimesh
import yaml

from conftest import (config_path, PANDA_READY, PANDA_URDF, TWO_LINK_URDF, two_link_scene,
                      write_yaml)
from workspace_pf_planner.cli import run

RESULT_KEYS = {'status', 'message', 'joint_names', 'path', 'trajectory', 'iterations',
               'planning_time', 'min_clearance'}
PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def _two_link(**changes):
    return two_link_scene((0.0, 1.5, 0.0), **changes)


def _panda_scene(tmp_path, panda_share, **changes):
    document = {'version': 1, 'robot': {'urdf': PANDA_URDF, 'package_paths': [panda_share]},
                'joints': [f'panda_joint{i}' for i in range(1, 8)],
                'start': {f'panda_joint{i}': v for i, v in enumerate(PANDA_READY, start=1)},
                'goal': {f'panda_joint{i}': v for i, v in enumerate(
                    (0.8, -0.3, 0.4, -1.9, -0.3, 1.9, 0.2), start=1)},
                'fixed': {'panda_finger_joint1': 0.04},
                'obstacles': [{'name': 'table', 'type': 'box', 'size': [1.0, 1.0, 0.04],
                               'position': [0.5, 0.0, -0.05]}]}
    document.update(changes)
    return write_yaml(tmp_path, document)


def _fast_params(tmp_path, base, **values):
    """A parameter file: ``base`` from config/ with some values changed."""
    document = yaml.safe_load(open(config_path(base), encoding='utf-8'))
    document['/**']['ros__parameters'].update(values)
    return write_yaml(tmp_path, document, 'params.yaml')


def test_seed_scene_reaches_and_writes_result(tmp_path, capsys):
    """Show exit 0 and a result JSON with exactly the SCENE_FORMAT keys and consistent shapes."""
    output = tmp_path / 'result.json'
    code = run([config_path('two_link_scene.yaml'), '--params', config_path('two_link.yaml'),
                '--output', str(output)])
    assert code == 0
    assert 'reached' in capsys.readouterr().out
    document = json.loads(output.read_text())
    assert RESULT_KEYS <= set(document)
    assert set(document) - RESULT_KEYS <= {'path_length', 'duration'}  # compatible extras
    assert document['status'] == 'reached'
    assert document['joint_names'] == ['joint1', 'joint2']
    path = np.array(document['path'])
    np.testing.assert_allclose(path[0], [0.0, 0.0])
    np.testing.assert_allclose(path[-1], [1.6, -0.6], atol=0.01)
    trajectory = document['trajectory']
    assert set(trajectory) == {'time_from_start', 'positions', 'velocities', 'accelerations'}
    times = np.array(trajectory['time_from_start'])
    assert np.all(np.diff(times) > 0.0) and times[0] > 0.0
    assert np.array(trajectory['positions']).shape == (len(times), 2)
    assert np.array(trajectory['velocities']).shape == (len(times), 2)
    # The scene's straight joint-space motion is free: taken without a descent.
    assert document['iterations'] == 0 and len(document['path']) == 2
    assert document['planning_time'] > 0.0 and document['min_clearance'] > 0.0


def test_urdf_on_command_line(tmp_path):
    """Show --urdf supplies the robot of a scene without robot.urdf."""
    document = _two_link()
    del document['robot']
    assert run([write_yaml(tmp_path, document), '--urdf', TWO_LINK_URDF, '--quiet']) == 0


@pytest.mark.parametrize('changes, words', [
    ({'obstacles': [{'name': 'x', 'type': 'cone', 'position': [0, 0, 0]}]}, 'cone'),
    ({'obstacles': [{'name': 'x', 'type': 'box', 'size': [1, -1, 1], 'position': [0, 0, 0]}]},
     'size'),
    ({'start': {'joint1': float('nan'), 'joint2': 0.0}}, 'joint1'),
    ({'goal': {'joint1': 0.2, 'elbow': 0.1}}, 'elbow'),
    ({'goal': {'joint1': 0.2}}, 'joint2'),
    ({'robot': {'urdf': 'missing.urdf'}}, 'missing.urdf'),
])
def test_malformed_scene_exits_2_with_message(tmp_path, capsys, changes, words):
    """Show malformed scenes exit 2 with an error on stderr naming the problem."""
    output = tmp_path / 'result.json'
    code = run([write_yaml(tmp_path, _two_link(**changes)), '--output', str(output)])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith('error:') and words in err
    assert json.loads(output.read_text())['status'] == 'invalid_input'


def test_bad_yaml_and_bad_params_exit_2(tmp_path, capsys):
    """Show unparsable scene YAML and an out-of-range parameter file exit 2."""
    bad = tmp_path / 'bad.yaml'
    bad.write_text('start: [unclosed\n')
    assert run([str(bad)]) == 2
    assert 'YAML' in capsys.readouterr().err
    params = _fast_params(tmp_path, 'two_link.yaml', step_size=0.0)
    assert run([write_yaml(tmp_path, _two_link()), '--params', params]) == 2
    assert 'step_size' in capsys.readouterr().err


def test_mesh_obstacle_relative_to_scene(tmp_path):
    """Show a mesh obstacle's file is found relative to the scene file and planned around."""
    (tmp_path / 'meshes').mkdir()
    trimesh.creation.box((0.2, 0.2, 1.0)).export(str(tmp_path / 'meshes' / 'crate.stl'))
    scene = write_yaml(tmp_path, _two_link(obstacles=[
        {'name': 'crate', 'type': 'mesh', 'file': 'meshes/crate.stl',
         'position': [0.0, 1.6, 0.0]}]))
    output = tmp_path / 'result.json'
    assert run([scene, '--params', config_path('two_link.yaml'), '--output', str(output),
                '--quiet']) == 0
    assert json.loads(output.read_text())['min_clearance'] > 0.0


def test_goal_out_of_limits_exits_1(tmp_path, capsys):
    """Show a goal beyond the limits is planned-but-not-reached: exit 1 and its status."""
    output = tmp_path / 'result.json'
    scene = write_yaml(tmp_path, _two_link(goal={'joint1': 0.5, 'joint2': 3.0}))
    assert run([scene, '--output', str(output)]) == 1
    document = json.loads(output.read_text())
    assert document['status'] == 'goal_out_of_limits'
    assert 'joint2' in document['message']
    assert 'trajectory' not in document
    assert 'goal_out_of_limits' in capsys.readouterr().out


def test_impossible_time_limit_exits_1(tmp_path):
    """Show a plan that runs out of its tiny time budget exits 1 with a failure status."""
    output = tmp_path / 'result.json'
    params = _fast_params(tmp_path, 'planar_polygon.yaml', time_limit=0.001,
                          try_direct_motion=False)
    assert run([config_path('planar_polygon_scene.yaml'), '--params', params, '--output',
                str(output)]) == 1
    document = json.loads(output.read_text())
    assert document['status'] != 'reached' and document['message']


def test_mimic_in_fixed(tmp_path, capsys, panda_share):
    """Show a mimic joint in fixed passes when it agrees with its master and exits 2 if not."""
    params = _fast_params(tmp_path, 'panda.yaml', time_limit=2.0)
    agree = _panda_scene(tmp_path, panda_share, fixed={'panda_finger_joint1': 0.04,
                                                       'panda_finger_joint2': 0.04})
    assert run([agree, '--params', params, '--quiet']) == 0
    disagree = _panda_scene(tmp_path, panda_share, fixed={'panda_finger_joint1': 0.04,
                                                          'panda_finger_joint2': 0.02})
    assert run([disagree, '--params', params]) == 2
    assert 'panda_finger_joint2' in capsys.readouterr().err


def _assert_png(path):
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > 10_000


def test_plot_two_link_scene(tmp_path):
    """Show --plot writes a non-empty PNG of the planar two-link scene."""
    picture = tmp_path / 'two_link.png'
    assert run([config_path('two_link_scene.yaml'), '--params', config_path('two_link.yaml'),
                '--plot', str(picture), '--quiet']) == 0
    _assert_png(picture)


def test_plot_polygon_scene(tmp_path):
    """Show --plot writes a non-empty PNG of the planar polygon scene."""
    picture = tmp_path / 'polygon.png'
    assert run([config_path('planar_polygon_scene.yaml'), '--params',
                config_path('planar_polygon.yaml'), '--plot', str(picture), '--quiet']) == 0
    _assert_png(picture)


def test_plot_panda_scene(tmp_path, panda_share):
    """Show --plot writes a non-empty PNG (joint and clearance panels) for a Panda scene."""
    picture = tmp_path / 'panda.png'
    params = _fast_params(tmp_path, 'panda.yaml', time_limit=2.0)
    assert run([_panda_scene(tmp_path, panda_share), '--params', params, '--plot',
                str(picture), '--quiet']) == 0
    _assert_png(picture)


def test_plot_failed_plan(tmp_path):
    """Show --plot also draws a plan that did not reach its goal."""
    picture = tmp_path / 'failed.png'
    scene = write_yaml(tmp_path, _two_link(goal={'joint1': 0.5, 'joint2': 3.0}))
    assert run([scene, '--plot', str(picture), '--quiet']) == 1
    _assert_png(picture)
