# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planner sees a point cloud: the demo's Panda scene sensed, planned, checked exactly."""

import numpy as np

from cloud_helpers import cloud_message, robot_surface
from conftest import config_path, PANDA_SHARE, PANDA_URDF
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.perception.cloud_layer import CloudIntake
from workspace_pf_planner.perception.pointcloud import cloud_fields
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.scene import load_scene, resolve_problem


def box_surface_points(obstacle, spacing, rng):
    """Return points on an axis-aligned box obstacle's faces, with 2 mm noise."""
    half = 0.5 * np.asarray(obstacle.size)
    centre = obstacle.T_world_obstacle[:3, 3]
    points = []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        gu = np.arange(-half[u], half[u], spacing)
        gv = np.arange(-half[v], half[v], spacing)
        U, V = np.meshgrid(gu, gv)
        for sign in (-1.0, 1.0):
            face = np.zeros((U.size, 3))
            face[:, u], face[:, v], face[:, axis] = U.ravel(), V.ravel(), sign * half[axis]
            points.append(face + centre)
    cloud = np.vstack(points)
    return cloud + rng.normal(0.0, 0.002, cloud.shape)


def test_plan_around_a_sensed_post_is_free_of_the_exact_post():
    """A sensed post blocks the straight move; the plan around the cloud misses the exact post."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    problem = resolve_problem(load_scene(config_path('panda_scene.yaml')),
                              RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE]),
                              params.planned_joints or None)
    robot = RobotGeometry(problem.model)
    rng = np.random.default_rng(4)
    T_links = problem.model.link_pose_array(problem.start)
    sensed = [o for o in problem.obstacles if o.name != 'table']
    cloud = np.vstack([box_surface_points(o, 0.005, rng) for o in sensed]
                      + [robot_surface(problem.model, T_links, 20000)])
    layer = CloudIntake(robot, 0.02, 0.02).take(cloud_fields(cloud_message(cloud)), np.eye(4),
                                                T_links)
    table = [o for o in problem.obstacles if o.name == 'table']
    world = CollisionWorld(robot, table + list(layer.obstacles()))
    truth = CollisionWorld(robot, problem.obstacles)
    straight = problem.start + (problem.goal - problem.start) * np.linspace(0, 1, 50)[:, None]
    assert world.first_collision(straight) >= 0
    result = Planner(world, params).plan(problem.start, problem.goal)
    assert result.status == 'reached', result.message
    path = result.trajectory.positions
    for a, b in zip(path[:-1], path[1:]):
        assert truth.first_collision(a + (b - a) * np.linspace(0, 1, 20)[:, None]) < 0
