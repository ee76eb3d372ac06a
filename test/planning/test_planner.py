# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.planner: plans reached and verified, failures reported."""

import os

import fcl
import numpy as np
import pytest

from conftest import config_path, PANDA_READY
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.model.robot_model import RobotModel

from .support import (cage_planner, check_reached_plan, PANDA_GOAL, panda_scene_planner,
                      scene_planner, two_link_planner_with)


def test_two_link_free_space_reaches_goal(two_link_model):
    """Show the two-link arm reaches its goal without obstacles, with a verified trajectory."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml'))
    planner = Planner(CollisionWorld(RobotGeometry(two_link_model), []), params)
    start, goal = np.array([-1.0, 0.5]), np.array([2.0, -1.5])
    result = planner.plan(start, goal)
    check_reached_plan(planner, result, start, goal)


def test_panda_free_space_reaches_goal(panda_model):
    """Show the Panda reaches a goal in free space within a short time limit."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(time_limit=3.0)
    planner = Planner(CollisionWorld(RobotGeometry(panda_model), []), params)
    start, goal = np.array(PANDA_READY), np.array(PANDA_GOAL)
    result = planner.plan(start, goal)
    check_reached_plan(planner, result, start, goal)


def test_goal_on_joint_limits_is_timed_within_them(panda_model):
    """Show a goal with joints exactly at their limits gives points never past them."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(time_limit=3.0)
    planner = Planner(CollisionWorld(RobotGeometry(panda_model), []), params)
    start = np.array(PANDA_READY)
    goal = start.copy()
    # Joints whose limits are not round numbers in binary, as 1.7628 and 3.7525 are not.
    for joint, limit in ((1, panda_model.lower_limits[1]), (5, panda_model.upper_limits[5])):
        goal[joint] = limit
    result = planner.plan(start, goal)
    assert result.reached, result.message
    positions = result.trajectory.positions
    assert np.all(positions >= panda_model.lower_limits)
    assert np.all(positions <= panda_model.upper_limits)
    assert np.array_equal(positions[-1], goal)


@pytest.mark.parametrize('scene_name, params_name', [
    ('two_link_scene.yaml', 'two_link.yaml'),
    pytest.param('planar_polygon_scene.yaml', 'planar_polygon.yaml', marks=pytest.mark.slow),
])
def test_seed_scenes_reach_goal_collision_free(scene_name, params_name):
    """Show the seed scenes are solved by the descent with a collision-free motion.

    Their straight joint-space motions are free: with ``try_direct_motion`` (the default)
    the plan takes it without descending, and it is the path the descent and shortcut give.
    """
    planner, start, goal = scene_planner(scene_name, params_name, try_direct_motion=False)
    result = planner.plan(start, goal)
    check_reached_plan(planner, result, start, goal)
    assert result.iterations > 0 and result.planning_time > 0.0
    direct_planner, _, _ = scene_planner(scene_name, params_name)
    direct = direct_planner.plan(start, goal)
    check_reached_plan(direct_planner, direct, start, goal)
    assert direct.iterations == 0 and 'straight joint-space motion' in direct.message
    np.testing.assert_array_equal(direct.path, result.path)
    np.testing.assert_array_equal(direct.trajectory.positions, result.trajectory.positions)


def test_blocked_direct_motion_leaves_the_plan_as_it_was():
    """Show a direct motion that collides changes nothing: the same descent and path."""
    planner, start, goal = panda_scene_planner()
    assert not planner.motion.search_motion_valid(start, goal, 0.03)  # the post blocks it
    results = []
    for direct in (True, False):
        params = planner.params.replace(try_direct_motion=direct, time_limit=10.0)
        results.append(Planner(planner.world, params).plan(start, goal))
    assert results[0].reached and results[0].iterations == results[1].iterations > 0
    np.testing.assert_array_equal(results[0].path, results[1].path)


@pytest.mark.slow
def test_plans_are_deterministic():
    """Show equal seeds give equal paths where the escapes draw random numbers.

    In the cage the descent stalls: the random walk and the tree sample configurations, so a
    plan depends on the seed; another seed gives another search, though the shortcuts may
    bring it to the same path (they do on some machines' floating point, not on others).
    """
    planner, start, goal = cage_planner(time_limit=60.0)
    first = planner.plan(start, goal)
    assert first.reached, first.message
    assert first.stats['random_walks'] >= 1 and first.stats['tree_nodes'] > 0, first.stats
    second = planner.plan(start, goal)
    np.testing.assert_array_equal(first.path, second.path)
    assert first.iterations == second.iterations and first.stats == second.stats
    other, _, _ = cage_planner(time_limit=60.0, random_seed=planner.params.random_seed + 1)
    reseeded = other.plan(start, goal)
    assert reseeded.reached, reseeded.message
    assert (reseeded.iterations, reseeded.stats) != (first.iterations, first.stats) or \
        reseeded.path.shape != first.path.shape or np.any(reseeded.path != first.path)


def test_clearance_measured_later_is_the_plans_own():
    """Show a plan asked not to measure its clearance leaves NaN, and path_clearance gives it.

    The node publishes the trajectory first and measures the clearance after.
    """
    planner, start, goal = scene_planner('two_link_scene.yaml', 'two_link.yaml')
    measured = planner.plan(start, goal)
    unmeasured = planner.plan(start, goal, measure_clearance=False)
    assert unmeasured.reached and np.isnan(unmeasured.min_clearance)
    np.testing.assert_array_equal(unmeasured.trajectory.positions,
                                  measured.trajectory.positions)
    later = planner.trajectory_clearance(unmeasured.trajectory, start)
    assert later == measured.min_clearance and later > 0.0


def test_goal_in_collision_is_reported():
    """Show a goal inside an obstacle gives goal_in_collision naming the obstacle."""
    planner = two_link_planner_with([
        Obstacle('post', 'cylinder', pose_matrix((1.5, 0.0, 0.0)), radius=0.1, length=1.0)])
    start = np.array([1.6, -0.6])
    result = planner.plan(start, np.zeros(2))
    assert result.status == 'goal_in_collision'
    assert 'goal' in result.message and 'post' in result.message
    assert not result.reached and result.trajectory is None
    np.testing.assert_allclose(result.path, start[None])


def test_start_in_collision_is_reported():
    """Show a start inside an obstacle gives start_in_collision naming the obstacle."""
    planner = two_link_planner_with([
        Obstacle('post', 'cylinder', pose_matrix((1.5, 0.0, 0.0)), radius=0.1, length=1.0)])
    result = planner.plan(np.zeros(2), np.array([1.6, -0.6]))
    assert result.status == 'start_in_collision'
    assert 'start' in result.message and 'post' in result.message


def test_goal_out_of_limits_is_reported():
    """Show a goal beyond a joint limit gives goal_out_of_limits naming the joint."""
    planner, start, _ = scene_planner('two_link_scene.yaml', 'two_link.yaml')
    result = planner.plan(start, np.array([0.5, 3.0]))
    assert result.status == 'goal_out_of_limits'
    assert 'joint2' in result.message and 'limits' in result.message
    result = planner.plan(start, np.array([0.5, np.nan]))
    assert result.status == 'invalid_input'
    result = planner.plan(start, np.array([0.5]))
    assert result.status == 'invalid_input'


def test_unreachable_within_time_limit_fails_with_reason():
    """Show a plan stopped by a tiny time limit fails, keeps its path and says why."""
    planner, start, goal = scene_planner('planar_polygon_scene.yaml', 'planar_polygon.yaml',
                                         time_limit=1e-3, escape_local_minima=False,
                                         try_direct_motion=False)
    result = planner.plan(start, goal)
    assert not result.reached
    assert result.status in ('timeout', 'max_iterations', 'local_minimum')
    assert result.message
    np.testing.assert_allclose(result.path[0], start)


@pytest.mark.slow
def test_ur5_goal_where_non_convex_link_hulls_touch_is_reached():
    """Show a goal where the UR5 forearm's convex hull touches the wrist is still reached.

    The forearm mesh is long and non-convex: in this folded pose (from the generated UR5
    benchmark problems) its hull touches wrist_2's while the meshes are apart, so the
    search and verification must let the meshes decide.
    """
    from conftest import PANDA_SHARE
    urdf = os.path.join(PANDA_SHARE, 'example-robot-data', 'robots', 'ur_description', 'urdf',
                        'ur5_robot.urdf')
    params = PlannerParameters.from_yaml(config_path('ur5.yaml'))
    model = RobotModel.from_urdf_file(urdf, [PANDA_SHARE], params.planned_joints)
    goal = np.array([-2.2837, -1.1775, 1.3567, 2.5202, -0.9944, -1.6403])
    start = goal + np.array([0.8, 0.3, -0.3, 0.0, 0.0, 0.5])
    table = Obstacle('table', 'box', pose_matrix((0.0, 0.0, -0.045)), size=(1.6, 1.6, 0.05))
    world = CollisionWorld(RobotGeometry(model), [table])
    robot = world.robot
    robot.pose(goal)
    forearm, wrist = model.link_index('forearm_link'), model.link_index('wrist_2_link')
    i = int(np.nonzero(robot.element_links == forearm)[0][0])
    j = int(np.nonzero(robot.element_links == wrist)[0][0])
    assert fcl.collide(robot.shape(i, False), robot.shape(j, False), fcl.CollisionRequest(),
                       fcl.CollisionResult())
    assert not world.in_collision(goal, exact=True)
    planner = Planner(world, params)
    result = planner.plan(start, goal)
    check_reached_plan(planner, result, start, goal)
