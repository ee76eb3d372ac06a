# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of scene: reading scene files, resolving them against a robot, result documents."""

import numpy as np
import pytest
import trimesh

from conftest import config_path, PANDA_URDF, two_link_scene, write_yaml
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.planning.result import PlanResult
from workspace_pf_planner.scene import load_scene, resolve_problem, result_to_dict

RESULT_KEYS = {'status', 'message', 'joint_names', 'path', 'trajectory', 'iterations',
               'planning_time', 'min_clearance'}


def _two_link(**changes):
    return two_link_scene((1.0, 1.0, 0.0), **changes)


def test_seed_scene_loads():
    """Show config/two_link_scene.yaml loads with its URDF relative to the scene file."""
    scene = load_scene(config_path('two_link_scene.yaml'))
    assert scene.urdf_path == config_path('two_link.urdf')
    assert scene.joints == ('joint1', 'joint2')
    assert scene.goal == {'joint1': 1.6, 'joint2': -0.6}
    ball = scene.obstacles[0]
    assert ball.name == 'ball' and ball.kind == 'sphere'
    assert ball.radius == pytest.approx(0.15)
    np.testing.assert_allclose(ball.T_world_obstacle[:3, 3], [1.76, 1.33, 0.0])


def test_every_obstacle_type_and_pose(tmp_path):
    """Show boxes, spheres, cylinders and meshes (file relative to the scene) are read."""
    (tmp_path / 'meshes').mkdir()
    trimesh.creation.box((0.1, 0.2, 0.3)).export(str(tmp_path / 'meshes' / 'part.stl'))
    c = float(np.cos(np.pi / 4))
    path = write_yaml(tmp_path, _two_link(obstacles=[
        {'name': 'table', 'type': 'box', 'size': [1, 2, 0.05], 'position': [0.5, 0, -0.3],
         'orientation': [0, 0, c, c]},
        {'name': 'can', 'type': 'cylinder', 'radius': 0.03, 'length': 0.14,
         'position': [0.4, 0.2, 0.4]},
        {'name': 'ball', 'type': 'sphere', 'radius': 0.1, 'position': [0.3, -0.3, 0.5]},
        {'name': 'part', 'type': 'mesh', 'file': 'meshes/part.stl', 'scale': [2, 2, 2],
         'position': [0.6, 0, 0.2]}]))
    table, can, ball, part = load_scene(path).obstacles
    assert table.size == (1.0, 2.0, 0.05)
    np.testing.assert_allclose(table.T_world_obstacle[:3, 0], [0, 1, 0], atol=1e-12)
    assert can.length == pytest.approx(0.14) and ball.radius == pytest.approx(0.1)
    assert part.mesh_path == str(tmp_path / 'meshes' / 'part.stl')
    assert part.mesh_scale == (2.0, 2.0, 2.0)


@pytest.mark.parametrize('changes, words', [
    ({'obstacles': [{'name': 'x', 'type': 'cone', 'position': [0, 0, 0]}]}, 'cone'),
    ({'obstacles': [{'name': 'x', 'type': 'box', 'size': [1, -1, 1], 'position': [0, 0, 0]}]},
     'size'),
    ({'obstacles': [{'name': 'x', 'type': 'sphere', 'radius': 0.0, 'position': [0, 0, 0]}]},
     'radius'),
    ({'obstacles': [{'name': 'x', 'type': 'sphere', 'radius': 0.1, 'position': [0, 0]}]},
     'position'),
    ({'obstacles': [{'name': 'x', 'type': 'sphere', 'radius': 0.1, 'position': [0, 0, 0],
                     'colour': 'red'}]}, 'colour'),
    ({'obstacles': [{'name': 'x', 'type': 'mesh', 'file': 'nope.stl', 'position': [0, 0, 0]}]},
     'nope.stl'),
    ({'start': {'joint1': float('nan'), 'joint2': 0.0}}, 'joint1'),
    ({'start': {'joint1': 'zero', 'joint2': 0.0}}, 'joint1'),
    ({'version': 2}, 'version'),
    ({'goals': {}}, 'goals'),
])
def test_malformed_scene_raises_input_error(tmp_path, changes, words):
    """Show malformed scenes raise InputError with a message naming the problem."""
    with pytest.raises(InputError, match=words):
        load_scene(write_yaml(tmp_path, _two_link(**changes)))


def test_bad_yaml_and_missing_goal(tmp_path):
    """Show unparsable YAML and a scene without goal are input errors."""
    bad = tmp_path / 'bad.yaml'
    bad.write_text('start: {joint1: 0.0\n')
    with pytest.raises(InputError, match='YAML'):
        load_scene(str(bad))
    document = _two_link()
    del document['goal']
    with pytest.raises(InputError, match='goal'):
        load_scene(write_yaml(tmp_path, document))


def test_resolve_problem_vectors(two_link_model):
    """Show start and goal become planned-joint vectors in model order."""
    scene = load_scene(config_path('two_link_scene.yaml'))
    problem = resolve_problem(scene, two_link_model)
    np.testing.assert_allclose(problem.start, [0.0, 0.0])
    np.testing.assert_allclose(problem.goal, [1.6, -0.6])
    assert problem.model.joint_names == ('joint1', 'joint2')


def test_resolve_unknown_and_missing_joints(tmp_path, two_link_model):
    """Show unknown joint names and missing goal values are input errors naming the joints."""
    scene = load_scene(write_yaml(tmp_path, _two_link(goal={'joint1': 0.1, 'joint7': 0.0})))
    with pytest.raises(InputError, match='joint7'):
        resolve_problem(scene, two_link_model)
    scene = load_scene(write_yaml(tmp_path, _two_link(goal={'joint1': 0.1})))
    with pytest.raises(InputError, match='joint2'):
        resolve_problem(scene, two_link_model)


def _panda_scene(tmp_path, panda_share, **changes):
    document = {'version': 1, 'robot': {'urdf': PANDA_URDF, 'package_paths': [panda_share]},
                'joints': [f'panda_joint{i}' for i in range(1, 8)],
                'start': {f'panda_joint{i}': v for i, v in enumerate(
                    (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785), start=1)},
                'goal': {f'panda_joint{i}': v for i, v in enumerate(
                    (0.8, -0.3, 0.4, -1.9, -0.3, 1.9, 0.2), start=1)}}
    document.update(changes)
    return load_scene(write_yaml(tmp_path, document))


def test_fixed_and_mimic_joints(tmp_path, panda_model, panda_share):
    """Show fixed joints are held, a mimic fixed in agreement passes and in disagreement fails."""
    scene = _panda_scene(tmp_path, panda_share, fixed={'panda_finger_joint1': 0.03,
                                                       'panda_finger_joint2': 0.03})
    problem = resolve_problem(scene, panda_model)
    values = problem.model.variable_values(problem.start)
    assert values['panda_finger_joint1'] == pytest.approx(0.03)
    assert values['panda_finger_joint2'] == pytest.approx(0.03)
    scene = _panda_scene(tmp_path, panda_share, fixed={'panda_finger_joint1': 0.03,
                                                       'panda_finger_joint2': 0.01})
    with pytest.raises(InputError, match='panda_finger_joint2'):
        resolve_problem(scene, panda_model)
    scene = _panda_scene(tmp_path, panda_share, fixed={'panda_joint1': 0.0})
    with pytest.raises(InputError, match='panda_joint1'):
        resolve_problem(scene, panda_model)


def test_fixed_outside_limits_is_a_warning(tmp_path, panda_model, panda_share):
    """Show a fixed value outside its limits is taken as given with a warning."""
    scene = _panda_scene(tmp_path, panda_share, fixed={'panda_finger_joint1': 0.05})
    problem = resolve_problem(scene, panda_model)
    assert problem.model.variable_values(problem.start)['panda_finger_joint1'] == 0.05
    assert any('panda_finger_joint1' in w for w in problem.warnings)


def test_result_document_keys():
    """Show a reached result's document has the SCENE_FORMAT keys, failures lack trajectory."""
    from workspace_pf_planner.execution.limits import JointLimits
    from workspace_pf_planner.execution.timing import smooth_trajectory
    path = np.array([[0.0, 0.0], [0.1, -0.1]])
    trajectory = smooth_trajectory(path, JointLimits([1.0, 1.0], [1.0, 1.0], [10.0, 10.0]),
                                   lambda Q: -1).trajectory
    result = PlanResult('reached', 'ok', ('a', 'b'), path, 3, 0.01, 0.2, trajectory, 0.14)
    document = result_to_dict(result)
    assert RESULT_KEYS <= set(document)
    assert set(document['trajectory']) == {'time_from_start', 'positions', 'velocities',
                                           'accelerations'}
    failed = result_to_dict(PlanResult('timeout', 'slow', ('a', 'b'), path[:1],
                                       min_clearance=float('inf')))
    assert 'trajectory' not in failed and failed['min_clearance'] is None
