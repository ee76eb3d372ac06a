# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planner: τ = -∇U, plans of the seed scenes verified independently, early failures."""

import json
import os
import subprocess
import sys

import fcl
import numpy as np
import pytest

from conftest import config_path, PANDA_READY, REPO_ROOT
from workspace_pf_planner import planner as planner_module
from workspace_pf_planner.geometry import CollisionWorld, Obstacle, pose_matrix, RobotGeometry
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planner import Planner, PotentialField
from workspace_pf_planner.potentials import repulsive
from workspace_pf_planner.robot_model import RobotModel
from workspace_pf_planner.scene import load_scene, resolve_problem

PANDA_GOAL = (0.8, -0.3, 0.4, -1.9, -0.3, 1.9, 0.2)


def _scene_planner(scene_name, params_name, **changes):
    """Planner, start and goal of a scene file in config/ with its parameter file."""
    params = PlannerParameters.from_yaml(config_path(params_name)).replace(**changes)
    scene = load_scene(config_path(scene_name))
    model = RobotModel.from_urdf_file(scene.urdf_path, scene.package_paths)
    problem = resolve_problem(scene, model, params.planned_joints or None)
    world = CollisionWorld(RobotGeometry(problem.model, seed=params.random_seed),
                           problem.obstacles)
    return Planner(world, params), problem.start, problem.goal


def _fd_potential_gradient(field, q, h=1e-6):
    grad = np.zeros_like(q)
    for k in range(q.size):
        dq = np.zeros_like(q)
        dq[k] = h
        grad[k] = (field.torque(q + dq)[1] - field.torque(q - dq)[1]) / (2 * h)
    return grad


def _check_reached_plan(planner, result, start, goal):
    """Check a reached plan's path and trajectory, independently of the planner's checks."""
    model, world, params = planner.model, planner.world, planner.params
    assert result.status == 'reached', result.message
    assert result.joint_names == model.joint_names
    np.testing.assert_allclose(result.path[0], start)
    np.testing.assert_allclose(result.path[-1], goal, atol=params.goal_tolerance)
    traj = result.trajectory
    assert traj is not None
    assert traj.times[0] == 0.0
    assert np.all(np.diff(traj.times) > 0.0)
    np.testing.assert_allclose(traj.positions[0], start)
    np.testing.assert_allclose(traj.positions[-1], goal, atol=params.goal_tolerance)
    np.testing.assert_allclose(traj.velocities[0], 0.0)
    np.testing.assert_allclose(traj.velocities[-1], 0.0)
    assert np.all(traj.positions >= model.lower_limits - 1e-12)
    assert np.all(traj.positions <= model.upper_limits + 1e-12)
    assert np.all(np.abs(traj.velocities)
                  <= model.velocity_limits * params.velocity_scaling + 1e-9)
    # Every trajectory point, and the straight motion between consecutive ones every 1 mm of
    # joint motion, against the exact meshes.
    for q_a, q_b in zip(traj.positions[:-1], traj.positions[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(q_b - q_a) / 1e-3)))
        for s in np.linspace(0.0, 1.0, steps + 1):
            q = q_a + s * (q_b - q_a)
            assert not world.in_collision(q, exact=True), q
    if len(world.obstacles):
        clearance = min(world.clearance(q, exact=True) for q in traj.positions)
        assert clearance > 0.0
        assert result.min_clearance > 0.0


# --- the potential field ---------------------------------------------------------------------

@pytest.mark.parametrize('joint_gain', [0.0, 0.7])
def test_two_link_torque_is_minus_potential_gradient(two_link_model, joint_gain):
    """Show τ = -∇_q U by finite differences on the two-link arm without obstacles."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml')).replace(
        joint_attraction_gain=joint_gain, self_collision=False)
    world = CollisionWorld(RobotGeometry(two_link_model, self_collision=False), [])
    field = PotentialField(world, params, np.array([1.6, -0.6]))
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform(two_link_model.lower_limits, two_link_model.upper_limits)
        tau, U, metric = field.torque(q)
        assert U >= 0.0 and metric.shape == (2, 2)
        np.testing.assert_allclose(tau, -_fd_potential_gradient(field, q), atol=1e-6)


@pytest.mark.parametrize('joint_gain', [0.0, 0.3])
def test_panda_torque_is_minus_potential_gradient(panda_model, joint_gain):
    """Show τ = -∇_q U by finite differences on the Panda without obstacles."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(
        joint_attraction_gain=joint_gain, self_collision=False)
    world = CollisionWorld(RobotGeometry(panda_model, self_collision=False), [])
    field = PotentialField(world, params, np.array(PANDA_GOAL))
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = rng.uniform(*panda_model.sampling_bounds())
        tau, _, metric = field.torque(q)
        np.testing.assert_allclose(tau, -_fd_potential_gradient(field, q), atol=1e-6)
        np.testing.assert_allclose(metric, metric.T, atol=1e-12)
        assert np.all(np.linalg.eigvalsh(metric) >= joint_gain - 1e-9)


def test_torque_vanishes_at_goal(two_link_model):
    """Show τ = 0 and U = 0 at the goal of an obstacle-free field."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml'))
    world = CollisionWorld(RobotGeometry(two_link_model), [])
    goal = np.array([1.6, -0.6])
    tau, U, _ = PotentialField(world, params, goal).torque(goal)
    np.testing.assert_allclose(tau, 0.0, atol=1e-12)
    assert U == pytest.approx(0.0, abs=1e-12)


def test_repulsion_pushes_arm_away_from_obstacle(two_link_model):
    """Show a ball just above link2 adds a τ that lowers the arm (negative joint torques)."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml')).replace(
        attractive_gain=0.0, goal_influence_scaling=False)
    ball = Obstacle('ball', 'sphere', pose_matrix((1.5, 0.2, 0.0)), radius=0.1)
    world = CollisionWorld(RobotGeometry(two_link_model), [ball])
    field = PotentialField(world, params, np.zeros(2))
    tau, U, _ = field.torque(np.zeros(2))
    assert U > 0.0
    assert tau[0] < 0.0 and tau[1] < 0.0
    # A small step along τ lowers U.
    assert field.torque(1e-3 * tau / np.linalg.norm(tau))[1] < U


@pytest.mark.parametrize('kind', ['box', 'cylinder', 'sphere'])
def test_fixed_repulsive_points_follow_fcl_point_distances(two_link_model, kind):
    """Show the compiled field's fixed-point repulsion is Jᵀ F on FCL's point distances.

    Without attraction and floating points, τ and U are the fixed points' repulsion alone;
    the reference measures each point with FCL (``point_proximities``) and maps the force
    with the point's Jacobian.
    """
    params = PlannerParameters.from_yaml(config_path('two_link.yaml')).replace(
        attractive_gain=0.0, floating_repulsive=False, goal_influence_scaling=False,
        joint_attraction_gain=0.0, influence_distance=0.4, self_collision=False)
    shapes = {'box': dict(size=(0.3, 0.2, 0.4)), 'cylinder': dict(radius=0.12, length=0.5),
              'sphere': dict(radius=0.15)}
    obstacle = Obstacle('it', kind, pose_matrix((1.2, 0.45, 0.0), (0.2, 0.1, 0.3, 0.93)),
                        **shapes[kind])
    world = CollisionWorld(RobotGeometry(two_link_model, self_collision=False), [obstacle])
    field = PotentialField(world, params, np.zeros(2))
    points = field.repulsive_points
    rng = np.random.default_rng(4)
    checked = 0
    for q in rng.uniform(two_link_model.lower_limits, two_link_model.upper_limits, (2000, 2)):
        if world.in_collision(q, exact=True):
            continue
        p_world = points.positions(two_link_model.link_pose_array(q))
        rows = [(link, point, found) for link, point in zip(points.links, p_world)
                for found in world.point_proximities(point, field.influence)]
        # FCL's point distances to boxes and cylinders (a 1e-6 m probe sphere) are 1 µm
        # off; near ρ0 the force is too small for a relative comparison: skip those.
        if any(distance > 0.6 * field.influence[k] for _, _, (distance, _, k) in rows):
            continue
        tau_ref, U_ref = np.zeros(2), 0.0
        for link, point, (distance, p_obstacle, k) in rows:
            U, F = repulsive(np.array([distance]), (point - p_obstacle)[None] / distance,
                             field.obstacle_gain[k], field.influence[k])
            J = two_link_model.points_jacobians(q, np.array([link]), point[None])[0]
            tau_ref += J.T @ F[0]
            U_ref += float(U[0])
            checked += 1
        tau, U, _ = field.torque(q)
        np.testing.assert_allclose(tau, tau_ref, rtol=3e-4, atol=1e-12)
        assert U == pytest.approx(U_ref, rel=3e-4, abs=1e-12)
    assert checked > 20


def test_default_attractive_points_are_moving_link_origins(two_link_model):
    """Show the default attractive points are link2 and tool_link origins (not link1's)."""
    points = planner_module.attractive_control_points(two_link_model, PlannerParameters())
    names = [two_link_model.link_names[i] for i in points.links]
    assert names == ['link2', 'tool_link']
    np.testing.assert_allclose(points.points, 0.0)


# --- planning --------------------------------------------------------------------------------

def test_two_link_free_space_reaches_goal(two_link_model):
    """Show the two-link arm reaches its goal without obstacles, with a verified trajectory."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml'))
    planner = Planner(CollisionWorld(RobotGeometry(two_link_model), []), params)
    start, goal = np.array([-1.0, 0.5]), np.array([2.0, -1.5])
    result = planner.plan(start, goal)
    _check_reached_plan(planner, result, start, goal)


def test_panda_free_space_reaches_goal(panda_model):
    """Show the Panda reaches a goal in free space within a short time limit."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(time_limit=3.0)
    planner = Planner(CollisionWorld(RobotGeometry(panda_model), []), params)
    start, goal = np.array(PANDA_READY), np.array(PANDA_GOAL)
    result = planner.plan(start, goal)
    _check_reached_plan(planner, result, start, goal)


@pytest.mark.parametrize('scene_name, params_name', [
    ('two_link_scene.yaml', 'two_link.yaml'),
    ('planar_polygon_scene.yaml', 'planar_polygon.yaml'),
])
def test_seed_scenes_reach_goal_collision_free(scene_name, params_name):
    """Show the seed scenes are solved by the descent with a collision-free motion.

    Their straight joint-space motions are free: with ``try_direct_motion`` (the default)
    the plan takes it without descending, and it is the path the descent and shortcut give.
    """
    planner, start, goal = _scene_planner(scene_name, params_name, try_direct_motion=False)
    result = planner.plan(start, goal)
    _check_reached_plan(planner, result, start, goal)
    assert result.iterations > 0 and result.planning_time > 0.0
    direct_planner, _, _ = _scene_planner(scene_name, params_name)
    direct = direct_planner.plan(start, goal)
    _check_reached_plan(direct_planner, direct, start, goal)
    assert direct.iterations == 0 and 'straight joint-space motion' in direct.message
    np.testing.assert_array_equal(direct.path, result.path)
    np.testing.assert_array_equal(direct.trajectory.positions, result.trajectory.positions)


def test_blocked_direct_motion_leaves_the_plan_as_it_was():
    """Show a direct motion that collides changes nothing: the same descent and path."""
    planner, start, goal = _panda_scene_planner()
    assert not planner.motion_valid(start, goal, 0.03, exact=False)  # the post blocks it
    results = []
    for direct in (True, False):
        planner.params = planner.params.replace(try_direct_motion=direct, time_limit=10.0)
        results.append(planner.plan(start, goal))
    assert results[0].reached and results[0].iterations == results[1].iterations > 0
    np.testing.assert_array_equal(results[0].path, results[1].path)


def test_plans_are_deterministic():
    """Show equal seeds give equal paths."""
    planner, start, goal = _scene_planner('two_link_scene.yaml', 'two_link.yaml')
    first = planner.plan(start, goal)
    second = planner.plan(start, goal)
    np.testing.assert_array_equal(first.path, second.path)


def test_clearance_measured_later_is_the_plans_own():
    """Show a plan asked not to measure its clearance leaves NaN, and path_clearance gives it.

    The node publishes the trajectory first and measures the clearance after.
    """
    planner, start, goal = _scene_planner('two_link_scene.yaml', 'two_link.yaml')
    measured = planner.plan(start, goal)
    unmeasured = planner.plan(start, goal, measure_clearance=False)
    assert unmeasured.reached and np.isnan(unmeasured.min_clearance)
    np.testing.assert_array_equal(unmeasured.trajectory.positions,
                                  measured.trajectory.positions)
    later = planner.path_clearance(unmeasured.trajectory.positions)
    assert later == measured.min_clearance and later > 0.0


def _two_link_planner_with(obstacles, **changes):
    """Planner of the two-link arm with config/two_link.yaml among the given obstacles."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml')).replace(**changes)
    model = RobotModel.from_urdf_file(config_path('two_link.urdf'))
    return Planner(CollisionWorld(RobotGeometry(model), obstacles), params)


def test_goal_in_collision_is_reported():
    """Show a goal inside an obstacle gives goal_in_collision naming the obstacle."""
    planner = _two_link_planner_with([
        Obstacle('post', 'cylinder', pose_matrix((1.5, 0.0, 0.0)), radius=0.1, length=1.0)])
    start = np.array([1.6, -0.6])
    result = planner.plan(start, np.zeros(2))
    assert result.status == 'goal_in_collision'
    assert 'goal' in result.message and 'post' in result.message
    assert not result.reached and result.trajectory is None
    np.testing.assert_allclose(result.path, start[None])


def test_start_in_collision_is_reported():
    """Show a start inside an obstacle gives start_in_collision naming the obstacle."""
    planner = _two_link_planner_with([
        Obstacle('post', 'cylinder', pose_matrix((1.5, 0.0, 0.0)), radius=0.1, length=1.0)])
    result = planner.plan(np.zeros(2), np.array([1.6, -0.6]))
    assert result.status == 'start_in_collision'
    assert 'start' in result.message and 'post' in result.message


def test_goal_out_of_limits_is_reported():
    """Show a goal beyond a joint limit gives goal_out_of_limits naming the joint."""
    planner, start, _ = _scene_planner('two_link_scene.yaml', 'two_link.yaml')
    result = planner.plan(start, np.array([0.5, 3.0]))
    assert result.status == 'goal_out_of_limits'
    assert 'joint2' in result.message and 'limits' in result.message
    result = planner.plan(start, np.array([0.5, np.nan]))
    assert result.status == 'invalid_input'
    result = planner.plan(start, np.array([0.5]))
    assert result.status == 'invalid_input'


def test_unreachable_within_time_limit_fails_with_reason():
    """Show a plan stopped by a tiny time limit fails, keeps its path and says why."""
    planner, start, goal = _scene_planner('planar_polygon_scene.yaml', 'planar_polygon.yaml',
                                          time_limit=1e-3, escape_local_minima=False,
                                          try_direct_motion=False)
    result = planner.plan(start, goal)
    assert not result.reached
    assert result.status in ('timeout', 'max_iterations', 'local_minimum')
    assert result.message
    np.testing.assert_allclose(result.path[0], start)


def _panda_scene_planner():
    """Planner of config/panda_scene.yaml with config/panda.yaml (the demo's problem)."""
    from conftest import PANDA_SHARE, PANDA_URDF
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    scene = load_scene(config_path('panda_scene.yaml'))
    model = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE])
    problem = resolve_problem(scene, model, params.planned_joints or None)
    world = CollisionWorld(RobotGeometry(problem.model), problem.obstacles)
    return Planner(world, params), problem.start, problem.goal


def test_safe_fraction_is_free_of_contact():
    """Show the advancement step never skips a contact: dense samples up to it are free."""
    planner, start, goal = _panda_scene_planner()
    model, world = planner.model, planner.world
    rng = np.random.default_rng(11)
    steps_checked = 0
    while steps_checked < 25:
        q = rng.uniform(model.lower_limits, model.upper_limits)
        if world.in_collision(q):
            continue
        delta = rng.uniform(model.lower_limits, model.upper_limits) - q
        fraction = planner._safe_fraction(q, delta, 1.0)
        if fraction <= 0.0:
            continue
        steps_checked += 1
        reach = min(fraction, 1.0)
        clearance = [world.clearance(q + s * delta, exact=True)
                     for s in np.linspace(0.0, reach, 40)]
        assert min(clearance) > 0.0
        assert not any(world.in_collision(q + s * delta) for s in np.linspace(0.0, reach, 40))


def test_batched_certification_agrees_with_stepwise_advancement():
    """Show the rigorous check's batched bounds give the verdicts of one step at a time.

    Stretches the batch certifies (none left to step through) must be free at dense
    samples; both verdicts must occur, and some motions must be certified by the batch
    alone while others need steps.
    """
    planner, start, goal = _panda_scene_planner()
    model, world = planner.model, planner.world
    rng = np.random.default_rng(12)
    verdicts, alone = [], 0
    while len(verdicts) < 30:
        q_a = rng.uniform(model.lower_limits, model.upper_limits)
        if world.in_collision(q_a):
            continue
        delta = 0.4 * (rng.uniform(model.lower_limits, model.upper_limits) - q_a)
        total = float(np.abs(delta) @ planner.lever_arms)
        stepwise = planner._advance(q_a, delta, total, 0.005, 0.0, 1.0)
        assert planner.motion_valid(q_a, q_a + delta, 0.005, rigorous=True) == stepwise
        verdicts.append(stepwise)
        if not planner._uncertified(q_a, delta, total):
            alone += 1
            assert world.clearance(q_a + np.linspace(0.0, 1.0, 60)[:, None] * delta) > 0.0
    assert 0 < sum(verdicts) < len(verdicts)
    assert 0 < alone < len(verdicts)


@pytest.mark.parametrize('floating', [True, False])
def test_field_contact_verdict_is_the_collision_check(panda_model, floating):
    """Show the descent's contact verdict agrees with CollisionWorld.in_collision on hulls.

    With floating repulsive points it comes from their nearest points, without them from
    the collision check itself; both must say the same at configurations near the boxes.
    """
    boxes = [Obstacle(f'box{i}', 'box', pose_matrix((0.45 * np.cos(a), 0.45 * np.sin(a),
                                                     0.3 + 0.1 * i)), size=(0.15, 0.15, 0.15))
             for i, a in enumerate(np.linspace(0.0, 2 * np.pi, 6, endpoint=False))]
    world = CollisionWorld(RobotGeometry(panda_model), boxes)
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(
        floating_repulsive=floating)
    field = PotentialField(world, params, np.array(PANDA_READY))
    rng = np.random.default_rng(3)
    low, high = panda_model.sampling_bounds()
    touching = 0
    for _ in range(150):
        q = rng.uniform(low, high)
        verdict = field.evaluate(q)[3]
        assert verdict == world.in_collision(q, exact=False), q.tolist()
        touching += verdict
    assert 10 < touching < 140  # both answers occur


def test_link_pairs_ignore_the_joints_that_carry_both():
    """Show joints above both links of a pair do not count toward closing their distance."""
    planner, _, _ = _panda_scene_planner()
    model, robot = planner.model, planner.world.robot
    links_a = robot.element_links[robot.self_element_pairs[0]]
    links_b = robot.element_links[robot.self_element_pairs[1]]
    names = [(model.link_names[a], model.link_names[b]) for a, b in zip(links_a, links_b)]
    pair = names.index(('panda_link5', 'panda_link7'))
    # Joints 1-5 carry links 5 and 7 together; joints 6 and 7 move link 7 only.
    np.testing.assert_array_equal(planner._pair_joints[pair], [0, 0, 0, 0, 0, 1, 1])


def test_rigorous_check_finds_a_plate_the_search_steps_over():
    """Show conservative advancement catches a 2 mm plate between two free configurations."""
    def plate(angle):
        # A thin wall along the ray at ``angle``, 1.2-1.8 m from the base.
        centre = 1.5 * np.array([np.cos(angle), np.sin(angle), 0.0])
        return Obstacle('plate', 'box', pose_matrix(centre, (0, 0, np.sin(angle / 2),
                                                             np.cos(angle / 2))),
                        size=(0.6, 0.002, 1.0))
    planner = _two_link_planner_with([plate(0.75)])
    q_a, q_b = np.array([0.6, 0.0]), np.array([0.9, 0.0])
    assert not planner.world.in_collision(q_a) and not planner.world.in_collision(q_b)
    assert planner.world.in_collision(np.array([0.75, 0.0]))
    # Search samples about 20 cm of arm-tip motion apart step over the plate; the
    # verification does not.
    assert planner.motion_valid(q_a, q_b, 0.25, exact=False)
    assert not planner.motion_valid(q_a, q_b, 0.005, rigorous=True)
    # With the plate beyond the motion's end, the same motion is verified.
    assert _two_link_planner_with([plate(1.2)]).motion_valid(q_a, q_b, 0.005, rigorous=True)


def test_segment_through_a_small_ball_is_repaired_by_a_detour(panda_model):
    """Show a segment that fails verification is bypassed by one detour waypoint.

    A 1 cm ball sits 2 mm into the Panda's fingertips at the middle of a joint-1 swing (as
    a search segment can graze a shelf between its coarse checks); the repair inserts one
    waypoint whose two segments verify, without re-planning.
    """
    robot = RobotGeometry(panda_model)
    q_a = np.array(PANDA_READY)
    q_b = q_a + np.array([0.4, 0, 0, 0, 0, 0, 0])
    middle = 0.5 * (q_a + q_b)
    hand = panda_model.link_transforms(middle)['panda_hand'][:3, 3]
    # The arm's point nearest to a point 0.3 m below the hand, and the ball 2 mm into it.
    probe = hand - [0, 0, 0.3]
    nearest = CollisionWorld(robot, [Obstacle('probe', 'sphere', pose_matrix(probe),
                                              radius=0.01)])
    proximity = min(nearest.obstacle_proximities(middle, [1.0]), key=lambda p: p.distance)
    outward = (probe - proximity.p_world_link) / np.linalg.norm(probe - proximity.p_world_link)
    ball = Obstacle('ball', 'sphere', pose_matrix(proximity.p_world_link + 0.008 * outward),
                    radius=0.01)
    assert -0.0025 < CollisionWorld(robot, [ball]).clearance(middle) < -0.0015
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    planner = Planner(CollisionWorld(robot, [ball]), params)
    assert planner.world.in_collision(middle)
    assert not planner.path_valid(np.array([q_a, q_b]))[0]
    stats = {'repairs': 0}
    path, valid = planner._verify_and_repair(
        np.array([q_a, q_b]), PotentialField(planner.world, params, q_b), q_b,
        planner_module._Budget(params), np.random.default_rng(0), stats, detour_time=5.0,
        replan=False)
    assert valid and stats['repairs'] == 1
    assert len(path) == 3
    np.testing.assert_array_equal(path[[0, -1]], [q_a, q_b])
    assert planner.path_valid(path) == (True, -1)


def _cubby_around_the_hand(panda_model, q):
    """Four walls and a floor around the Panda's hand at ``q``, open above (a shelf bay)."""
    T = panda_model.link_transforms(q)['panda_hand_tcp']
    centre = T[:3, 3]
    walls = [Obstacle(name, 'box', pose_matrix(centre + offset), size=size) for name, offset, size
             in (('floor', (0, 0, -0.04), (0.3, 0.3, 0.01)),
                 ('left', (0, 0.14, 0.03), (0.3, 0.01, 0.14)),
                 ('right', (0, -0.14, 0.03), (0.3, 0.01, 0.14)),
                 ('front', (0.1, 0, 0.03), (0.01, 0.3, 0.14)),
                 ('back', (-0.13, 0, 0.03), (0.01, 0.3, 0.14)))]
    return walls, T


def test_tool_retreats_out_of_a_cubby_along_its_axis(panda_model):
    """Show the retreat moves the tool straight back along its z axis, orientation kept.

    The Panda's hand points down into a bay open above; the retreat must leave it upward
    (the tool's -z), each step free, and end clear of the walls. With a retreat distance of
    0 there is no retreat.
    """
    q = np.array(PANDA_READY)
    walls, T = _cubby_around_the_hand(panda_model, q)
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    planner = Planner(CollisionWorld(RobotGeometry(panda_model), walls), params)
    assert 0.0 < planner.world.clearance(q) < 0.1
    path = planner._retreat(q, 0.3)
    assert len(path) == 31
    end = panda_model.link_transforms(path[-1])['panda_hand_tcp']
    np.testing.assert_allclose(end[:3, 3], T[:3, 3] - 0.3 * T[:3, 2], atol=0.006)
    np.testing.assert_allclose(end[:3, :3], T[:3, :3], atol=0.02)
    assert all(planner.motion_valid(a, b, 0.005, rigorous=True) for a, b in zip(path, path[1:]))
    assert planner.world.clearance(path[-1]) > 0.05
    assert len(planner._retreat(q, 0.0)) == 1


def test_tool_lifts_out_of_a_cage_goal_where_retreats_are_blocked():
    """Show the lift takes the hand out of a cage goal (MotionBenchMaker), and the plan home.

    Backing the hand out along its axis is blocked within 2 cm: the wrist housing meets the
    cage's lower front bar. The lift raises the tool and draws it back toward the base with
    valid moves; the whole plan is then found and independently verified. (With step_size
    0.03 a descent from the lift's end reached the start alone; with 0.05 it stalls and the
    trees finish from the lift's end.)
    """
    from conftest import PANDA_SHARE, PANDA_URDF
    params = PlannerParameters.from_yaml(config_path('panda.yaml')).replace(time_limit=20.0)
    scene = load_scene(os.path.join(os.path.dirname(__file__), 'data', 'cage_scene.yaml'))
    model = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE])
    problem = resolve_problem(scene, model, params.planned_joints)
    planner = Planner(CollisionWorld(RobotGeometry(problem.model), problem.obstacles), params)
    start, goal = problem.start, problem.goal
    assert len(planner._retreat(goal, params.goal_retreat_distance)) <= 3
    lift = planner._lift(goal)
    tcp = problem.model.link_index('panda_hand_tcp')
    rise = (problem.model.link_pose_array(lift[-1])[tcp, 2, 3] -
            problem.model.link_pose_array(goal)[tcp, 2, 3])
    assert rise > 0.2
    assert all(planner.motion_valid(a, b, 0.02, exact=False) for a, b in zip(lift, lift[1:]))
    _check_reached_plan(planner, planner.plan(start, goal), start, goal)


def test_planar_arm_has_no_retreat_out_of_its_plane():
    """Show the two-link arm, whose tool z axis leaves its plane, gets no retreat nodes."""
    planner = _two_link_planner_with([])
    assert len(planner._retreat(np.array([0.3, 0.4]), 0.3)) == 1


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
    _check_reached_plan(planner, result, start, goal)


def test_shortcut_clearance_is_kept_by_the_shortened_path():
    """Show a larger shortcut_clearance gives a shortened Panda path that keeps it."""
    for clearance in (0.005, 0.03):
        planner, start, goal = _panda_scene_planner()
        planner.params = planner.params.replace(shortcut_clearance=clearance)
        result = planner.plan(start, goal)
        assert result.status == 'reached', result.message
        # The demo's descent passes more than 3 cm from the post: all of the path keeps it.
        assert result.min_clearance >= clearance


def test_kernel_loading_runs_every_kernel_when_it_must_compile(tmp_path):
    """Show load_compiled_kernels compiles every kernel even from an empty numba cache.

    The node and the scripts call it so that no plan compiles a kernel; compiling the field
    inside the descent's first evaluation outlasts a plan's time budget, and a descent that
    stopped there left the compiled loop uncompiled (a fresh clone's node then compiled it
    during its first goals). A process with its own empty cache directory compiles all.
    """
    script = (
        'import json, numba\n'
        'from workspace_pf_planner import kernels, planner\n'
        'planner.load_compiled_kernels()\n'
        'print(json.dumps({name: len(f.signatures) for name, f in vars(kernels).items()\n'
        '                  if isinstance(f, numba.core.registry.CPUDispatcher)}))\n')
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    done = subprocess.run([sys.executable, '-c', script], env=env, capture_output=True,
                          text=True, timeout=600, cwd=REPO_ROOT)
    assert done.returncode == 0, done.stderr
    signatures = json.loads(done.stdout.strip().splitlines()[-1])
    assert {'descend', 'first_sphere_contact', 'sphere_descent_field', 'forward_kinematics',
            'point_jacobians'} <= set(signatures)
    assert all(count >= 1 for count in signatures.values()), signatures
