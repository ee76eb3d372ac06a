# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Planners of the shipped scenes and an independent check of a reached plan."""

import os

import numpy as np

from conftest import config_path, PANDA_SHARE, PANDA_URDF, REPO_ROOT
from workspace_pf_planner.execution.interpolation import KinematicState
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.scene import load_scene, resolve_problem

# A collision-free Panda goal away from PANDA_READY [rad].
PANDA_GOAL = (0.8, -0.3, 0.4, -1.9, -0.3, 1.9, 0.2)


def scene_planner(scene_name, params_name, **changes):
    """Planner, start and goal of a scene file in config/ with its parameter file."""
    params = PlannerParameters.from_yaml(config_path(params_name)).replace(**changes)
    scene = load_scene(config_path(scene_name))
    model = RobotModel.from_urdf_file(scene.urdf_path, scene.package_paths)
    problem = resolve_problem(scene, model, params.planned_joints or None)
    world = CollisionWorld(RobotGeometry(problem.model, seed=params.random_seed),
                           problem.obstacles)
    return Planner(world, params), problem.start, problem.goal


def panda_scene_planner(**changes):
    """Planner of config/panda_scene.yaml with config/panda.yaml (the demo's problem)."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(**changes)
    scene = load_scene(config_path('panda_scene.yaml'))
    model = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE])
    problem = resolve_problem(scene, model, params.planned_joints or None)
    world = CollisionWorld(RobotGeometry(problem.model), problem.obstacles)
    return Planner(world, params), problem.start, problem.goal


def cage_planner(**changes):
    """Planner of test/data/cage_scene.yaml (a hand inside a cage) with config/panda.yaml."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(**changes)
    scene = load_scene(os.path.join(REPO_ROOT, 'test', 'data', 'cage_scene.yaml'))
    model = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE])
    problem = resolve_problem(scene, model, params.planned_joints)
    world = CollisionWorld(RobotGeometry(problem.model), problem.obstacles)
    return Planner(world, params), problem.start, problem.goal


def two_link_planner_with(obstacles, **changes):
    """Planner of the two-link arm with config/two_link.yaml among the given obstacles."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml')).replace(**changes)
    model = RobotModel.from_urdf_file(config_path('two_link.urdf'))
    return Planner(CollisionWorld(RobotGeometry(model), obstacles), params)


def check_reached_plan(planner, result, start, goal):
    """Check a reached plan's path and trajectory, independently of the planner's checks."""
    model, world, params = planner.model, planner.world, planner.params
    assert result.status == 'reached', result.message
    assert result.joint_names == model.joint_names
    np.testing.assert_allclose(result.path[0], start)
    np.testing.assert_allclose(result.path[-1], goal, atol=params.goal_tolerance)
    traj = result.trajectory
    assert traj is not None
    assert traj.times[0] > 0.0 and np.all(np.diff(traj.times) > 0.0)
    np.testing.assert_allclose(traj.positions[-1], goal, atol=params.goal_tolerance)
    np.testing.assert_allclose(traj.velocities[-1], 0.0)
    # The motion a controller at rest at the start makes of the points, every ~1 ms.
    ts = np.linspace(0.0, traj.duration, int(np.ceil(traj.duration / 1e-3)) + 1)
    q, v, _ = traj.sample_many(ts, KinematicState.at_rest(start))
    assert np.all(q >= model.lower_limits - 1e-9) and np.all(q <= model.upper_limits + 1e-9)
    assert np.all(np.abs(v) <= model.velocity_limits * params.velocity_scaling * 1.001)
    for q_a, q_b in zip(q[:-1], q[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(q_b - q_a) / 1e-3)))
        for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
            assert not world.in_collision(q_a + s * (q_b - q_a), exact=True), q_a
    if len(world.obstacles):
        clearance = world.clearance(q[::20], exact=True)
        assert clearance > 0.0
        assert result.min_clearance > 0.0
