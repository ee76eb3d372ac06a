# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of collision.sphere_sets: fitted spheres against the shapes they stand for."""

import numpy as np
import pytest
import trimesh

from collision_helpers import descent_proximities
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.sphere_sets import fitted_spheres
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix


@pytest.mark.parametrize('kind', ['box', 'cylinder', 'sphere'])
def test_descent_sphere_distances_follow_the_hull_distances(panda_model, panda_geometry, kind):
    """Show the descent's sphere distances lie within the fitted spheres' bounds of FCL's.

    The spheres lie inside each link's convex hull and every hull point lies within the
    element's deviation of them, so per (link, obstacle) and per checked link pair the sphere
    distance d_s and FCL's hull distance d_h satisfy d_h <= d_s <= d_h + deviation (both
    links' for link pairs). Near the obstacles both must find the same pairs within the
    influence distance, up to those bounds.
    """
    shapes = {'box': dict(size=(0.15, 0.15, 0.15)), 'cylinder': dict(radius=0.08, length=0.2),
              'sphere': dict(radius=0.09)}[kind]
    obstacles = [Obstacle(f'o{i}', kind, pose_matrix((0.45 * np.cos(a), 0.45 * np.sin(a),
                                                      0.3 + 0.1 * i), (0.2, 0.1, 0.0, 0.97)),
                          **shapes)
                 for i, a in enumerate(np.linspace(0.0, 2 * np.pi, 6, endpoint=False))]
    world = CollisionWorld(panda_geometry, obstacles)
    robot = panda_geometry
    deviation = {}
    for e, element in enumerate(robot.elements):
        deviation[element.link] = max(deviation.get(element.link, 0.0),
                                      robot.sphere_deviation[e])
    rng = np.random.default_rng(11)
    low, high = panda_model.sampling_bounds()
    cutoff = np.full(len(obstacles), 0.1)
    compared = self_compared = 0
    for _ in range(60):
        q = rng.uniform(low, high)
        near, own, _ = descent_proximities(world, q, cutoff, 0.1)
        exact = {(p.link, p.other): p.distance for p in world.obstacle_proximities(q, cutoff)}
        spheres = dict(zip(zip(near.link.tolist(), near.other.tolist()), near.distance))
        for key in set(exact) | set(spheres):
            d_h, d_s = exact.get(key, 0.1), spheres.get(key, 0.1)
            slack = deviation[key[0]] + 0.03 * abs(d_h) + 1e-6  # FCL's GJK: a few per cent
            # In contact only the sign matters (a sphere's depth is not the link's).
            floor = d_h - 1e-6 if d_h > 1e-9 else -np.inf
            assert floor <= d_s <= max(d_h, 0.0) + slack, (key, d_h, d_s)
            compared += key in exact and key in spheres
        exact_self = {(p.link, p.other): p.distance for p in robot.self_proximities(q, 0.1)}
        spheres_self = dict(zip(zip(own.link.tolist(), own.other.tolist()), own.distance))
        for key in set(exact_self) | set(spheres_self):
            d_h, d_s = exact_self.get(key, 0.1), spheres_self.get(key, 0.1)
            slack = deviation[key[0]] + deviation[key[1]] + 0.03 * abs(d_h) + 1e-6
            floor = d_h - 1e-6 if d_h > 1e-9 else -np.inf
            assert floor <= d_s <= max(d_h, 0.0) + slack, (key, d_h, d_s)
            self_compared += key in exact_self and key in spheres_self
    assert compared > 20 and self_compared > 20


def test_descent_rows_are_one_per_link_and_obstacle_whatever_lies_far(panda_geometry):
    """Show one repulsive row per (link, obstacle) in that order, unchanged by far boxes.

    A cloud's surface is hundreds of small boxes, several elements of a link near each; a
    thousand boxes out of reach add no row and change none.
    """
    rng = np.random.default_rng(3)
    near_boxes = [Obstacle(f'n{i}', 'box', pose_matrix(rng.uniform((0.2, -0.4, 0.1),
                                                                   (0.6, 0.4, 0.8))),
                           size=(0.01, 0.01, 0.01)) for i in range(300)]
    far_boxes = [Obstacle(f'f{i}', 'box', pose_matrix(rng.uniform((3.0, -1.0, 0.0),
                                                                  (4.0, 1.0, 1.0))),
                          size=(0.01, 0.01, 0.01)) for i in range(1000)]
    near_world = CollisionWorld(panda_geometry, near_boxes)
    mixed_world = CollisionWorld(panda_geometry, far_boxes[:500] + near_boxes + far_boxes[500:])
    low, high = panda_geometry.model.lower_limits, panda_geometry.model.upper_limits
    rows = 0
    for _ in range(20):
        q = rng.uniform(low, high)
        near, _, _ = descent_proximities(near_world, q, np.full(300, 0.2), 0.1)
        mixed, _, _ = descent_proximities(mixed_world, q, np.full(1300, 0.2), 0.1)
        keys = list(zip(near.link.tolist(), near.other.tolist()))
        assert keys == sorted(set(keys))
        np.testing.assert_array_equal(mixed.link, near.link)
        np.testing.assert_array_equal(mixed.other, near.other + 500)
        np.testing.assert_array_equal(mixed.distance, near.distance)
        rows += len(keys)
    assert rows > 200


def test_fitted_spheres_follow_a_box_within_the_tolerance():
    """Show the fitted spheres of a box lie inside it and reach within the tolerance of it.

    No sphere reaches out of the box; every surface point of a dense sample lies within the
    reported deviation of a sphere, and that deviation is about the tolerance.
    """
    box = trimesh.creation.box(extents=(0.1, 0.06, 0.3))
    tolerance = 0.01
    centres, radii, deviation = fitted_spheres(box.vertices, box.faces, tolerance)
    half = np.array([0.05, 0.03, 0.15])
    # A sphere's farthest reach out of the box along each face normal.
    reach = np.abs(centres) + radii[:, None] - half
    assert reach.max() <= 1e-9
    # Denser than the fitting's own check: between its samples the surface may lie a little
    # farther out (the exact check does not rely on the deviation).
    surface, _ = trimesh.sample.sample_surface(box, 50000, seed=7)
    outside = np.concatenate([
        (np.linalg.norm(chunk[:, None] - centres[None], axis=2) - radii).min(axis=1)
        for chunk in np.array_split(surface, 10)])
    assert outside.max() <= deviation + 2e-3
    assert deviation <= 1.5 * tolerance
    assert 3 <= len(radii) <= 100
