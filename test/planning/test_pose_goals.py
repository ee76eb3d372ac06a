# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Pose goals for the tool: reached and verified, position only, unreachable, out of reach."""

import math

import numpy as np
import pytest

from conftest import config_path, PANDA_READY, PANDA_SHARE, PANDA_URDF
from planning.support import cage_planner, PANDA_GOAL, panda_scene_planner
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.budget import Budget
from workspace_pf_planner.planning.field import PotentialField
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.planning.pose_goal import (matrix_quaternion, pose_control_points,
                                                     pose_targets, pose_test, PoseGoal,
                                                     quaternion_matrix, rotation_angle)
from workspace_pf_planner.planning.pose_search import (GOAL_APART, GOAL_CONFIGURATIONS,
                                                       goal_configurations, seed_descents)
from workspace_pf_planner.planning.result import Status
from workspace_pf_planner.planning.search import Search
from workspace_pf_planner.model.robot_model import RobotModel

TOOL = 'panda_hand_tcp'


def free_panda_planner(obstacles=(), **changes):
    """Return a Panda planner with config/panda.yaml among ``obstacles``."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(**changes)
    model = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE],
                                      planned_joints=params.planned_joints)
    return Planner(CollisionWorld(RobotGeometry(model), list(obstacles)), params)


def tool_pose(model, q):
    """Return the tool's pose (4, 4) at ``q``."""
    return model.link_pose_array(np.asarray(q, float))[model.link_index(TOOL)]


def pose_at(model, q, **tolerances):
    """Return the PoseGoal of the tool's pose at ``q``."""
    T = tool_pose(model, q)
    return PoseGoal(tuple(T[:3, 3]), tuple(matrix_quaternion(T[:3, :3])), **tolerances)


def check_pose_plan(planner, result, start, goal):
    """Check a reached pose plan: start, the final pose (recomputed) and the exact path."""
    model, world = planner.model, planner.world
    assert result.status == Status.REACHED, result.message
    np.testing.assert_allclose(result.path[0], start)
    position, angle = goal.errors(tool_pose(model, result.trajectory.positions[-1]))
    assert position <= goal.position_tolerance
    assert goal.position_only or angle <= goal.orientation_tolerance
    assert result.goal_position_error == pytest.approx(position, abs=1e-9)
    for q_a, q_b in zip(result.trajectory.positions[:-1], result.trajectory.positions[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(q_b - q_a) / 2e-3)))
        for s in np.linspace(0.0, 1.0, steps + 1):
            assert not world.in_collision(q_a + s * (q_b - q_a), exact=True)


def test_quaternion_round_trip_and_angle():
    """Show quaternion and matrix convert both ways and the relative angle is measured."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.standard_normal(4)
        q /= np.linalg.norm(q)
        R = quaternion_matrix(q)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        back = matrix_quaternion(R)
        assert min(np.linalg.norm(back - q), np.linalg.norm(back + q)) < 1e-9
    c, s = math.cos(0.3), math.sin(0.3)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    assert rotation_angle(np.eye(3), Rz) == pytest.approx(0.3)
    assert rotation_angle(Rz, Rz) == pytest.approx(0.0, abs=1e-12)


def test_pose_goal_refuses_bad_input():
    """Show a pose goal refuses a non-unit quaternion and a non-positive tolerance."""
    with pytest.raises(InputError, match='unit quaternion'):
        PoseGoal((0.5, 0.0, 0.5), (0.0, 0.0, 0.0, 2.0))
    with pytest.raises(InputError, match='position_tolerance'):
        PoseGoal((0.5, 0.0, 0.5), position_tolerance=0.0)


def test_pose_reached_in_a_free_scene():
    """Show the Panda's tool reaches a pose within 1 mm and 0.01 rad, no obstacles."""
    planner = free_panda_planner()
    start = np.array(PANDA_READY)
    goal = pose_at(planner.model, PANDA_GOAL)
    result = planner.plan_pose(start, goal)
    check_pose_plan(planner, result, start, goal)
    assert result.goal_orientation_error <= 0.01


def test_pose_reached_around_an_obstacle():
    """Show the tool reaches the demo's goal pose past the post of config/panda_scene.yaml."""
    planner, start, q_goal = panda_scene_planner()
    goal = pose_at(planner.model, q_goal)
    result = planner.plan_pose(start, goal)
    check_pose_plan(planner, result, start, goal)
    assert planner.path_clearance(result.trajectory.positions) > 0.0


def test_position_only_goal():
    """Show orientation tolerance π reaches the position whatever the orientation."""
    planner = free_panda_planner()
    start = np.array(PANDA_READY)
    T = tool_pose(planner.model, PANDA_GOAL)
    goal = PoseGoal(tuple(T[:3, 3]), (1.0, 0.0, 0.0, 0.0), orientation_tolerance=math.pi)
    assert goal.position_only
    result = planner.plan_pose(start, goal)
    check_pose_plan(planner, result, start, goal)


def test_pose_inside_an_obstacle_is_unreachable():
    """Show a pose inside a box no configuration reaches ends goal_unreachable, said why."""
    T = np.eye(4)
    T[:3, 3] = (0.5, 0.0, 0.4)
    block = Obstacle('block', 'box', T, size=(0.3, 0.3, 0.3))
    planner = free_panda_planner([block], time_limit=5.0)
    result = planner.plan_pose(np.array(PANDA_READY), PoseGoal((0.5, 0.0, 0.4)))
    assert result.status == Status.GOAL_UNREACHABLE, result.message
    assert 'no collision-free configuration' in result.message
    assert result.goal_position_error > 0.1


def test_pose_outside_reach_is_said_before_planning():
    """Show a pose 3 m away is refused as outside the reach, without an iteration."""
    planner = free_panda_planner()
    result = planner.plan_pose(np.array(PANDA_READY), PoseGoal((3.0, 0.0, 0.5)))
    assert result.status == Status.GOAL_UNREACHABLE
    assert 'outside the arm\'s reach' in result.message
    assert result.iterations == 0
    assert len(result.path) == 1


def test_unknown_pose_link_is_invalid_input():
    """Show a pose goal on a link the robot lacks is invalid input."""
    planner = free_panda_planner()
    result = planner.plan_pose(np.array(PANDA_READY), PoseGoal((0.5, 0.0, 0.5), link='nope'))
    assert result.status == Status.INVALID_INPUT
    assert 'nope' in result.message


def pose_search_of(planner, start, goal):
    """Return the pose field, test and a Search of ``goal`` as plan_pose sets them up."""
    model, params = planner.model, planner.params
    points = pose_control_points(model, TOOL, params.attractive_gain, goal.position_only)
    field_ = PotentialField(planner.world, params, start, (points, pose_targets(points, goal)),
                            joint_gain=0.0)
    search = Search(planner.motion, planner.tool_points, field_, start.copy(), Budget(params),
                    np.random.default_rng(0))
    return field_, pose_test(model, goal, TOOL), search


def test_seed_descents_end_at_the_pose_or_not_at_all():
    """Show the seeds' descents end within the aimed tolerances, and none out of reach.

    Seeds 0.5 rad about a configuration at the pose mostly reach it; every end reported
    is at the pose by a separate forward kinematics and within the joint limits.
    """
    planner = free_panda_planner()
    model, params = planner.model, planner.params
    goal = pose_at(model, PANDA_GOAL)
    points = pose_control_points(model, TOOL, params.attractive_gain, False)
    test = pose_test(model, goal, TOOL)
    rng = np.random.default_rng(0)
    seeds = np.clip(np.array(PANDA_GOAL) + 0.5 * rng.standard_normal((16, model.dof)),
                    model.lower_limits, model.upper_limits)
    ends = seed_descents(model, points, pose_targets(points, goal), test,
                         params.switch_distance, seeds)
    assert len(ends) >= 12
    for q in ends:
        position, angle = goal.errors(tool_pose(model, q))
        assert position <= test.position_tolerance and angle <= test.orientation_tolerance
        assert np.all(q >= model.lower_limits) and np.all(q <= model.upper_limits)
    far = PoseGoal((1.5, 0.0, 0.5))
    far_points = pose_control_points(model, TOOL, params.attractive_gain, far.position_only)
    assert len(seed_descents(model, far_points, pose_targets(far_points, far),
                             pose_test(model, far, TOOL), params.switch_distance,
                             seeds)) == 0


def test_goal_configurations_in_a_cage_are_free_and_at_the_pose():
    """Show the goal search finds configurations inside the cage: free, at the pose, apart."""
    planner, start, q_goal = cage_planner()
    goal = pose_at(planner.model, q_goal)
    field_, test, search = pose_search_of(planner, start, goal)
    found, tried = goal_configurations(search, field_, test, (start, start))
    assert 1 <= len(found) <= GOAL_CONFIGURATIONS and tried >= 1
    for k, q in enumerate(found):
        assert not planner.world.in_collision(q, exact=True)
        position, angle = goal.errors(tool_pose(planner.model, q))
        assert position <= test.position_tolerance and angle <= test.orientation_tolerance
        assert all(np.linalg.norm(q - other) >= GOAL_APART for other in found[:k])


def test_pose_in_a_cage_is_reached_through_goal_configurations():
    """Show a hand pose inside a cage, where the pose descent stalls, is reached and verified.

    The descent from the start is held off by the cage; the plan goes on to the goal
    configurations that the tool's attraction finds.
    """
    planner, start, q_goal = cage_planner(time_limit=5.0)
    goal = pose_at(planner.model, q_goal)
    result = planner.plan_pose(start, goal)
    check_pose_plan(planner, result, start, goal)
    assert result.stats['goal_configurations'] >= 1
