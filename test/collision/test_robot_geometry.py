# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of collision.robot_geometry: self-collision pairs, posing, reach."""

import numpy as np
import pytest

from collision_helpers import box
from conftest import PANDA_READY
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import element_geometry, Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.model.srdf import parse_srdf_disabled_pairs
from workspace_pf_planner.model.transforms import pose_matrix


def test_panda_self_collision_detected(panda_geometry):
    """Show some random Panda configurations collide with themselves, seen without obstacles."""
    world = CollisionWorld(panda_geometry, [])
    rng = np.random.default_rng(0)
    low, high = panda_geometry.model.sampling_bounds()
    colliding = [q for q in rng.uniform(low, high, size=(200, 7))
                 if panda_geometry.self_collides(q, exact=True)]
    assert colliding
    for q in colliding[:5]:
        assert world.in_collision(q)
        assert panda_geometry.self_proximities(q, 0.01)
    assert not world.in_collision(np.array(PANDA_READY))


def test_rebuilt_geometry_takes_given_pairs_and_poses_its_own_shapes(
        panda_model, panda_geometry):
    """Show checked_pairs replaces the sampling, and geometries sharing shapes pose apart.

    The node rebuilds the geometry when a held joint moves, with the pairs sampled before;
    the link meshes are shared, the FCL objects posed per geometry.
    """
    some = panda_geometry.self_pairs[:3]
    assert len(panda_geometry.self_pairs) > len(some) > 0
    built = element_geometry.cache_info()
    other = RobotGeometry(panda_model, checked_pairs=some)
    assert other.self_pairs == tuple(some)
    after = element_geometry.cache_info()
    assert after.misses == built.misses, 'the meshes and hulls were built again'
    assert after.hits == built.hits + len(other.elements)
    box = Obstacle('box', 'box', pose_matrix([0.5, 0.0, 0.4]), size=(0.1, 0.1, 0.1))
    ready, folded = np.array(PANDA_READY), np.array(PANDA_READY) + [0.8, 0, 0, 0, 0, 0, 0]
    expected = [CollisionWorld(panda_geometry, [box]).clearance(q) for q in (ready, folded)]
    world_a = CollisionWorld(panda_geometry, [box])
    world_b = CollisionWorld(other, [box])
    world_a.robot.pose(ready)
    world_b.robot.pose(folded)  # moves only the other geometry's objects
    assert world_a.clearance(ready) == pytest.approx(expected[0], abs=1e-9)
    assert world_b.clearance(folded) == pytest.approx(expected[1], abs=1e-9)
    assert abs(expected[0] - expected[1]) > 0.01


def test_srdf_disabled_pairs_parse_and_apply(panda_model, panda_geometry):
    """Show SRDF disable_collisions pairs parse and remove those links from the checked pairs."""
    srdf = """<?xml version="1.0"?>
<robot name="panda">
  <disable_collisions link1="panda_link0" link2="panda_link5" reason="Never"/>
  <disable_collisions link1="panda_link1" link2="panda_hand" reason="Never"/>
  <disable_collisions link1="panda_link2"/>
</robot>"""
    pairs = parse_srdf_disabled_pairs(srdf)
    assert pairs == frozenset({('panda_link0', 'panda_link5'), ('panda_link1', 'panda_hand')})
    names = panda_model.link_names

    def checked(geometry):
        return {frozenset((names[a], names[b])) for a, b in geometry.self_pairs}

    before = checked(panda_geometry)
    assert frozenset(('panda_link0', 'panda_link5')) in before
    after = checked(RobotGeometry(panda_model, pairs))
    assert after == before - {frozenset(p) for p in pairs}
    with pytest.raises(InputError, match='SRDF'):
        parse_srdf_disabled_pairs('<robot><disable_collisions link1="a"</robot>')


def test_reach_radius_holds_the_robot_and_culls_only_unreachable_obstacles(panda_model,
                                                                           panda_geometry):
    """Show every link sphere lies within reach_radius, and only farther obstacles are culled."""
    reach = panda_geometry.reach_radius()
    rng = np.random.default_rng(6)
    for q in rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (50, 7)):
        T = panda_geometry.pose(q)
        centres = panda_geometry.element_sphere_centres(T)
        assert np.all(np.linalg.norm(centres, axis=1) + panda_geometry.element_radii <= reach)
    near = box('near', (reach + 0.5, 0.0, 0.0), (0.1, 0.1, 0.1))
    far = box('far', (reach + 1.5, 0.0, 0.0), (0.1, 0.1, 0.1))
    world = CollisionWorld(panda_geometry, [far, near])
    np.testing.assert_array_equal(world.active_obstacles, [1])
    # Queries about the active obstacle still name it by its index in the world.
    reaching = np.array(PANDA_READY)
    assert world.clearance(reaching) == pytest.approx(
        CollisionWorld(panda_geometry, [near]).clearance(reaching))
    assert [p.other for p in world.obstacle_proximities(reaching, np.full(2, 10.0))] \
        and all(p.other == 1 for p in world.obstacle_proximities(reaching, np.full(2, 10.0)))
