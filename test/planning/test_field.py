# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.field: τ = -∇U, the repulsion, and the contact verdict."""

import numpy as np
import pytest

from conftest import config_path, PANDA_READY
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.field import PotentialField
from workspace_pf_planner.kernels.potentials import repulsive

from .support import PANDA_GOAL


def fd_potential_gradient(field, q, h=1e-6):
    """Return ∇_q U by central differences."""
    grad = np.zeros_like(q)
    for k in range(q.size):
        dq = np.zeros_like(q)
        dq[k] = h
        grad[k] = (field.torque(q + dq).potential - field.torque(q - dq).potential) / (2 * h)
    return grad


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
        np.testing.assert_allclose(tau, -fd_potential_gradient(field, q), atol=1e-6)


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
        np.testing.assert_allclose(tau, -fd_potential_gradient(field, q), atol=1e-6)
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


@pytest.mark.slow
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
