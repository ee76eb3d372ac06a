# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of collision.broad_phase: the compiled bounds stay under FCL's distances."""

import fcl
import numpy as np
import pytest
import trimesh

from collision_helpers import box
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.kernels.hull_bounds import hull_box_bound
from workspace_pf_planner.model.transforms import pose_matrix


def _mixed_world(panda_geometry, tmp_path):
    """Return the Panda among a rotated box, a cylinder, a sphere and a non-convex mesh."""
    path = str(tmp_path / 'ring.stl')
    trimesh.creation.annulus(r_min=0.08, r_max=0.14, height=0.1).export(path)
    tilt = (0.2, 0.1, 0.0, 0.97)
    return CollisionWorld(panda_geometry, [
        box('shelf', (0.5, 0.1, 0.4), (0.3, 0.5, 0.04), tilt),
        Obstacle('post', 'cylinder', pose_matrix((0.3, -0.4, 0.3), tilt), radius=0.06,
                 length=0.6),
        Obstacle('ball', 'sphere', pose_matrix((0.1, 0.4, 0.6)), radius=0.1),
        Obstacle('ring', 'mesh', pose_matrix((-0.4, 0.2, 0.5), tilt), mesh_path=path),
    ])


def _signed_distance(obstacle, centre, radius, points):
    """Return numpy signed distances (N,) of points to an obstacle (a mesh: its sphere)."""
    if obstacle.kind == 'mesh':
        return np.linalg.norm(points - centre, axis=1) - radius
    T = obstacle.T_world_obstacle
    local = (points - T[:3, 3]) @ T[:3, :3]
    if obstacle.kind == 'sphere':
        return np.linalg.norm(local, axis=1) - obstacle.radius
    if obstacle.kind == 'box':
        q = np.abs(local) - 0.5 * np.asarray(obstacle.size)
    else:
        q = np.stack([np.hypot(local[:, 0], local[:, 1]) - obstacle.radius,
                      np.abs(local[:, 2]) - 0.5 * obstacle.length], axis=1)
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


@pytest.fixture(scope='module')
def mixed(panda_geometry, tmp_path_factory):
    """Return the mixed world, configurations near its obstacles and their link poses."""
    world = _mixed_world(panda_geometry, tmp_path_factory.mktemp('ring'))
    model = world.model
    rng = np.random.default_rng(3)
    Q = rng.uniform(model.lower_limits, model.upper_limits, (400, model.dof))
    poses = model.link_pose_batch(Q)
    bounds = world.broad_phase.obstacle_bounds(poses, np.inf)
    # Keep configurations with some pair near (refined by every stage), some clear.
    near = np.flatnonzero(bounds.min(axis=(1, 2)) < 0.05)[:30]
    Q = Q[near]
    return world, Q, poses[near]


def test_bounds_never_exceed_fcl_distances(mixed):
    """Show every pair's bound, refined or not, is at most FCL's exact-mesh distance.

    The Panda's meshes against a box, a cylinder, a sphere and a non-convex mesh, at
    configurations that bring links within centimetres of them.
    """
    world, Q, poses = mixed
    robot = world.robot
    checked = near = 0
    for refine in (0.0, 0.05, np.inf):
        bounds = world.broad_phase.obstacle_bounds(poses, refine)
        for k, q in enumerate(Q):
            robot.pose(q, poses[k])
            for e in world.broad_phase.moving_elements.tolist():
                for column, o in enumerate(world.active_obstacles.tolist()):
                    distance = fcl.distance(robot.shape(e, True), world.obstacle_objects[o],
                                            fcl.DistanceRequest(), fcl.DistanceResult())
                    bound = bounds[k, e, column]
                    assert bound <= max(distance, 0.0) + 1e-9, (refine, k, e, o)
                    checked += 1
                    near += bound < 0.05
    assert checked > 3000 and near > 50


def test_bounds_are_the_staged_refinement(mixed):
    """Show the bounds are numpy's staged refinement: fully refined where below the query.

    Fully refined (inf), a bound is the largest of the bounding spheres', the exact shape's
    against the element's bounding sphere, and the nearest cover sphere's; a query refining
    below r gives that value wherever it is under r, and never more.
    """
    world, Q, poses = mixed
    broad, robot = world.broad_phase, world.robot
    full = broad.obstacle_bounds(poses, np.inf)
    centres = robot.element_sphere_centres(poses)  # (K, E, 3)
    for e in broad.moving_elements.tolist():
        first, count = robot.cover_starts[e], robot.cover_counts[e]
        links = robot.cover_links[first:first + count]
        T = poses[:, links]  # (K, C, 4, 4)
        covers = np.einsum('kcij,cj->kci', T[..., :3, :3],
                           robot.cover_centres[first:first + count]) + T[..., :3, 3]
        for column, o in enumerate(world.active_obstacles.tolist()):
            obstacle = world.obstacles[o]
            centre, radius = broad.active_centres[column], broad.active_radii[column]
            spheres = np.linalg.norm(centres[:, e] - centre, axis=1) - radius - \
                robot.element_radii[e]
            exact = _signed_distance(obstacle, centre, radius, centres[:, e]) - \
                robot.element_radii[e]
            fine = (_signed_distance(obstacle, centre, radius, covers.reshape(-1, 3)).reshape(
                len(Q), count) - robot.cover_radii[first:first + count]).min(axis=1)
            np.testing.assert_allclose(full[:, e, column],
                                       np.maximum(np.maximum(spheres, exact), fine),
                                       atol=1e-12)
    for refine in (0.0, 0.02, 0.1):
        bounds = broad.obstacle_bounds(poses, refine)
        below = bounds < refine
        assert below.any() and (~below).any()
        np.testing.assert_allclose(bounds[below], full[below], atol=1e-12)
        assert np.all(bounds <= full + 1e-12)
        assert np.all(full[~below] >= refine)


def test_hull_bounds_never_exceed_fcl_hull_distances(panda_geometry):
    """Show the hull vertices' bound of a link against a box is at most FCL's hull distance.

    600 small boxes, some rotated, around the Panda at 40 configurations: every pair whose
    sphere bound is under 5 cm; the hull's bound is the larger one for many of them.
    """
    rng = np.random.default_rng(4)
    turns = rng.normal(size=(600, 4))
    turns[::2] = (0.0, 0.0, 0.0, 1.0)
    turns /= np.linalg.norm(turns, axis=1)[:, None]
    boxes = [Obstacle(f'b{i}', 'box', pose_matrix(rng.uniform([-0.6, -0.6, 0.0],
                                                              [0.8, 0.6, 1.1]), turns[i]),
                      size=tuple(rng.uniform(0.01, 0.2, 3))) for i in range(600)]
    world = CollisionWorld(panda_geometry, boxes)
    broad, robot, model = world.broad_phase, world.robot, world.model
    Q = rng.uniform(model.lower_limits, model.upper_limits, (40, model.dof))
    poses = model.link_pose_batch(Q)
    bounds = broad.obstacle_bounds(poses, np.inf)
    checked = raised = 0
    for k, q in enumerate(Q):
        robot.pose(q, poses[k])
        for e, column in zip(*np.nonzero(bounds[k] < 0.05)):
            if not broad.covers.moves[e] or not robot.hull_counts[e]:
                continue
            hull = hull_box_bound(poses[k, robot.element_links[e]], e, column, broad.covers,
                                  broad.kernel_obstacles, -np.inf)
            distance = fcl.distance(robot.shape(e, False),
                                    world.obstacle_objects[world.active_obstacles[column]],
                                    fcl.DistanceRequest(), fcl.DistanceResult())
            assert hull <= max(distance, 0.0) + 1e-9, (k, e, column, hull, distance)
            checked += 1
            raised += hull > bounds[k, e, column] + 1e-3
    assert checked > 200 and raised > checked // 2, (checked, raised)
