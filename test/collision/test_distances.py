# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of collision.distances through a world: nearest points, depths, the mesh rule."""

import fcl
import numpy as np
import pytest
import trimesh

from collision_helpers import box, by_link, cube_mesh_obstacle
from conftest import one_mesh_link_urdf
from workspace_pf_planner.collision.distances import MESH_SEARCH_MARGIN
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.model.transforms import pose_matrix


def test_box_obstacle_distance_and_nearest_points(two_link_geometry):
    """Show link1's distance and nearest points to a box beside it are the analytic ones."""
    # At q = 0 link1 spans x [0, 1], |y|, |z| <= 0.05; the box spans x, y [0.4, 0.6].
    world = CollisionWorld(two_link_geometry, [box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2))])
    prox = by_link(world, np.zeros(2), 1.0)['link1']
    assert prox.distance == pytest.approx(0.35, abs=1e-6)
    assert not prox.penetrating
    assert prox.p_world_link[1] == pytest.approx(0.05, abs=1e-6)
    assert prox.p_world_other[1] == pytest.approx(0.4, abs=1e-6)
    assert 0.4 - 1e-6 <= prox.p_world_link[0] <= 0.6 + 1e-6
    np.testing.assert_allclose(prox.p_world_other[[0, 2]], prox.p_world_link[[0, 2]],
                               atol=1e-6)
    assert world.clearance(np.zeros(2)) == pytest.approx(0.35, abs=1e-6)


def test_box_distance_across_a_corner_is_exact(two_link_geometry):
    """Show a box-to-box distance across a corner is the true one, never an overestimate."""
    # link2 at q = 0 spans x [1, 2], |y|, |z| <= 0.04; the box spans x, y [0.4, 0.6],
    # |z| <= 0.1: the gap is dx = 0.4, dy = 0.36, overlapping in z.
    world = CollisionWorld(two_link_geometry, [box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2))])
    prox = by_link(world, np.zeros(2), 1.0)['link2']
    expected = float(np.hypot(0.4, 0.36))
    assert prox.distance == pytest.approx(expected, abs=1e-4)
    assert np.linalg.norm(prox.p_world_link - prox.p_world_other) == pytest.approx(
        prox.distance, abs=1e-6)


def test_point_distance_to_box_face(two_link_geometry):
    """Show a point beside a box face is at the face distance, nearest the foot point."""
    world = CollisionWorld(two_link_geometry, [box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2))])
    ((distance, p_obstacle, index),) = world.point_proximities(np.array([0.5, 0.0, 0.0]),
                                                               np.array([1.0]))
    assert index == 0
    assert distance == pytest.approx(0.4, abs=1e-5)
    np.testing.assert_allclose(p_obstacle, [0.5, 0.4, 0.0], atol=1e-5)


def test_rotated_box_obstacle_distance(two_link_geometry):
    """Show an obstacle's orientation is applied: a box turned 90° about z shows its long side."""
    # A 0.6 x 0.1 x 0.2 box turned by 90°: its long side now runs along y, from y = 0.2.
    c = np.cos(np.pi / 4)
    world = CollisionWorld(two_link_geometry, [
        box('b', (0.5, 0.5, 0.0), (0.6, 0.1, 0.2), (0.0, 0.0, c, c))])
    prox = by_link(world, np.zeros(2), 1.0)['link1']
    assert prox.distance == pytest.approx(0.2 - 0.05, abs=1e-6)


def test_mesh_obstacle_nearest_points_are_on_the_right_bodies(two_link_geometry, tmp_path):
    """Show p_world_link lies on the link and p_world_other on a mesh obstacle (not swapped)."""
    world = CollisionWorld(two_link_geometry, [cube_mesh_obstacle(tmp_path, (0.5, 0.5, 0.0))])
    prox = by_link(world, np.zeros(2), 1.0)['link1']
    assert prox.distance == pytest.approx(0.35, abs=1e-6)
    assert prox.p_world_link[1] == pytest.approx(0.05, abs=1e-6)
    assert prox.p_world_other[1] == pytest.approx(0.4, abs=1e-6)


@pytest.mark.parametrize('obstacle, depth', [
    (Obstacle('box', 'box', pose_matrix((0.5, 0.0, 0.0)), size=(0.2, 0.2, 0.2)), 0.15),
    (Obstacle('ball', 'sphere', pose_matrix((0.5, 0.1, 0.0)), radius=0.1), 0.05),
    (Obstacle('can', 'cylinder', pose_matrix((0.5, 0.1, 0.0)), radius=0.1, length=0.5), 0.05),
])
def test_penetration_is_negative_with_its_depth(two_link_geometry, obstacle, depth):
    """Show a link inside a primitive obstacle reports distance -depth, penetrating, colliding."""
    world = CollisionWorld(two_link_geometry, [obstacle])
    prox = by_link(world, np.zeros(2), 0.3)['link1']
    assert prox.penetrating
    assert prox.distance == pytest.approx(-depth, abs=1e-3)
    assert world.in_collision(np.zeros(2), exact=True)
    assert world.in_collision(np.zeros(2), exact=False)
    assert world.clearance(np.zeros(2)) == pytest.approx(-depth, abs=1e-3)


def test_mesh_obstacle_penetration_is_negative(two_link_geometry, tmp_path):
    """Show a link through a mesh obstacle reports a negative distance, never a silent zero."""
    world = CollisionWorld(two_link_geometry, [cube_mesh_obstacle(tmp_path, (0.5, 0.0, 0.0))])
    prox = by_link(world, np.zeros(2), 0.3)['link1']
    assert prox.penetrating
    assert prox.distance < 0.0
    assert world.in_collision(np.zeros(2))
    assert world.clearance(np.zeros(2)) < 0.0


@pytest.mark.parametrize('obstacle', [
    Obstacle('box', 'box', pose_matrix((0.5, 0.0, 0.0)), size=(0.4, 0.4, 0.4)),
    Obstacle('ball', 'sphere', pose_matrix((0.5, 0.0, 0.0)), radius=0.2),
    Obstacle('can', 'cylinder', pose_matrix((0.5, 0.0, 0.0)), radius=0.2, length=0.4),
])
def test_point_inside_obstacle_is_negative(two_link_geometry, obstacle):
    """Show a point 0.1 m deep inside an obstacle reports a negative distance, not zero."""
    world = CollisionWorld(two_link_geometry, [obstacle])
    ((distance, _, _),) = world.point_proximities(np.array([0.5, 0.1, 0.0]), np.array([0.3]))
    assert distance < -0.05


def test_fig_5_5_edge_through_obstacle_between_control_points(two_link_geometry):
    """Show Fig. 5.5: fixed points clear an obstacle that the floating point finds on the edge."""
    # A ball centred on link1's middle, far from the link origins (0, 0), (1, 0), (2, 0).
    world = CollisionWorld(two_link_geometry, [
        Obstacle('ball', 'sphere', pose_matrix((0.5, 0.0, 0.0)), radius=0.1)])
    q = np.zeros(2)
    model = two_link_geometry.model
    for link in ('link1', 'link2', 'tool_link'):
        point = model.point_position(q, link, (0, 0, 0))
        for distance, _, _ in world.point_proximities(point, np.array([2.0])):
            assert distance > 0.3
    prox = by_link(world, q, 0.3)['link1']
    assert prox.distance <= 0.0
    assert prox.penetrating
    assert world.in_collision(q, exact=True)


def test_obstacles_beyond_cutoff_give_no_proximity(two_link_geometry):
    """Show an obstacle farther than its cutoff produces no proximity, a nearer one does."""
    world = CollisionWorld(two_link_geometry, [
        Obstacle('far', 'sphere', pose_matrix((0.5, 1.0, 0.0)), radius=0.1),
        Obstacle('near', 'sphere', pose_matrix((0.5, -0.3, 0.0)), radius=0.1)])
    q = np.zeros(2)
    found = world.obstacle_proximities(q, np.array([0.3, 0.3]))
    assert {world.obstacle_names[p.other] for p in found} == {'near'}
    assert all(p.distance < 0.3 for p in found)
    assert world.obstacle_proximities(q, np.array([0.1, 0.1])) == []
    per_obstacle = world.obstacle_proximities(q, np.array([1.0, 0.1]))
    assert {world.obstacle_names[p.other] for p in per_obstacle} == {'far'}
    assert world.point_proximities(np.array([0.5, 0.0, 0.0]), np.array([0.1, 0.1])) == []
    assert world.clearance(q, cutoff=0.05) == pytest.approx(0.05)


def test_concave_link_hull_contact_is_decided_by_the_mesh(tmp_path):
    """Show an obstacle in a concave link's notch touches its hull, and the mesh decides."""
    # A link shaped like a U (three boxes in one mesh), open toward +x: its convex hull
    # covers the notch x in [0.05, 0.2], |y| < 0.05, which the exact mesh leaves empty.
    parts = [trimesh.creation.box((0.05, 0.2, 0.05), trimesh.transformations.translation_matrix(
        (0.025, 0.0, 0.0)))]
    for y in (-0.075, 0.075):
        parts.append(trimesh.creation.box((0.2, 0.05, 0.05),
                                          trimesh.transformations.translation_matrix(
                                              (0.1, y, 0.0))))
    path = str(tmp_path / 'u.stl')
    trimesh.util.concatenate(parts).export(path)
    model = RobotModel.from_urdf_string(one_mesh_link_urdf(path))
    world = CollisionWorld(RobotGeometry(model), [
        Obstacle('peg', 'sphere', pose_matrix((0.13, 0.0, 0.0)), radius=0.02)])
    q = np.zeros(1)
    element = 0
    world.robot.pose(q)
    hull = fcl.distance(world.robot.shape(element, False), world.obstacle_objects[0],
                        fcl.DistanceRequest(), fcl.DistanceResult())
    assert hull <= 0.0  # the peg is inside the hull
    assert not world.in_collision(q, exact=False)
    assert not world.in_collision(q, exact=True)
    assert world.clearance(q, exact=True) == pytest.approx(0.05 - 0.02, abs=1e-4)
    assert world.clearance(q, exact=False) == pytest.approx(0.05 - 0.02, abs=1e-4)
    # The search's batched check and the verification's distances agree with the mesh.
    assert world.first_collision([q], exact=False) == -1
    assert world.obstacle_distance(element, 0) == pytest.approx(0.03, abs=1e-4)
    # Half a millimetre outside the hull, between the arms' ends, the mesh is 3.4 cm away:
    # hull distances under MESH_SEARCH_MARGIN give way to the mesh's.
    beyond = CollisionWorld(RobotGeometry(model), [
        Obstacle('peg', 'sphere', pose_matrix((0.2205, 0.0, 0.0)), radius=0.02)])
    beyond.robot.pose(q)
    hull = fcl.distance(beyond.robot.shape(element, False), beyond.obstacle_objects[0],
                        fcl.DistanceRequest(), fcl.DistanceResult())
    assert 0.0 < hull < MESH_SEARCH_MARGIN
    mesh = np.hypot(0.0205, 0.05) - 0.02
    assert beyond.obstacle_distance(element, 0) == pytest.approx(mesh, abs=1e-3)
    assert beyond.clearance(q, exact=False) == pytest.approx(mesh, abs=1e-3)
    # With the peg moved into the U's arm, every check sees the contact.
    touching = CollisionWorld(RobotGeometry(model), [
        Obstacle('peg', 'sphere', pose_matrix((0.13, 0.075, 0.0)), radius=0.03)])
    assert touching.in_collision(q, exact=False) and touching.first_collision([q]) == 0
