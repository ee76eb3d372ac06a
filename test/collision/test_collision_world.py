# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of collision.world: checks against FCL on every pair, clearance, culling."""

import fcl
import numpy as np
import pytest

from collision_helpers import box, fcl_collides, panda_scene_world
from conftest import PANDA_READY
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix


def test_empty_world_is_free(two_link_geometry):
    """Show a world without obstacles has no proximities and infinite clearance."""
    world = CollisionWorld(two_link_geometry, [])
    assert world.obstacle_proximities(np.zeros(2), np.zeros(0)) == []
    assert world.clearance(np.zeros(2)) == np.inf
    assert not world.in_collision(np.zeros(2))


def test_panda_exact_and_convex_checks_agree(panda_geometry):
    """Show exact-mesh and hull checks agree on the Panda, whose collision meshes are convex."""
    world = CollisionWorld(panda_geometry, [
        box('table', (0.5, 0.0, 0.2), (0.4, 0.8, 0.05)),
        Obstacle('ball', 'sphere', pose_matrix((0.3, 0.3, 0.6)), radius=0.1)])
    rng = np.random.default_rng(0)
    low, high = panda_geometry.model.sampling_bounds()
    outcomes = []
    for _ in range(40):
        q = rng.uniform(low, high)
        exact = world.in_collision(q, exact=True)
        assert exact == world.in_collision(q, exact=False)
        outcomes.append(exact)
    assert any(outcomes) and not all(outcomes)
    assert not world.in_collision(np.array(PANDA_READY))
    assert world.clearance(np.array(PANDA_READY)) > 0.0


def test_collision_check_agrees_with_fcl_on_every_pair(panda_model, panda_geometry):
    """Show both checks give FCL's verdict on all pairs, one q or a motion.

    The exact check screens its pairs with rigorous bounds (cover spheres), the search's
    (hulls) on the fitted spheres; FCL decides what they leave. The reference here asks FCL
    about every pair.
    """
    world = panda_scene_world(panda_geometry)
    rng = np.random.default_rng(3)
    Q = rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (150, 7))
    for exact in (True, False):
        reference = np.array([fcl_collides(world, q, exact) for q in Q])
        assert 0 < reference.sum() < len(Q)  # both verdicts occur
        single = np.array([world.in_collision(q, exact=exact) for q in Q])
        np.testing.assert_array_equal(single, reference)
        first = int(np.argmax(reference))
        assert world.first_collision(Q, exact=exact) == first


@pytest.mark.slow
def test_spheres_leave_fcl_few_pairs_along_motions(panda_model, panda_geometry, monkeypatch):
    """Show the search's check along dense motions keeps FCL's verdicts with few FCL calls.

    The wrist links' bounding spheres overlap in every configuration; the fitted spheres
    clear most such pairs, so FCL sees far fewer pairs than the bounding spheres leave.
    """
    world = CollisionWorld(panda_geometry, [])
    rng = np.random.default_rng(5)
    low, high = panda_model.lower_limits, panda_model.upper_limits
    samples = rng.uniform(low, high, (400, 7))
    touching = [q for q in samples if fcl_collides(world, q, exact=False)]
    free = [q for q in samples if not fcl_collides(world, q, exact=False)]
    firsts, calls, open_checks = [], 0, 0
    original = fcl.collide

    def counted(*args):
        nonlocal calls
        calls += 1
        return original(*args)

    for q_a, q_b in zip(free[:12], touching[:6] + free[12:18]):
        Q = q_a + np.linspace(0.0, 1.0, 80)[:, None] * (q_b - q_a)
        single = [fcl_collides(world, q, exact=False) for q in Q]
        first = single.index(True) if any(single) else -1
        checked = Q if first < 0 else Q[:first + 1]
        open_checks += int(np.sum(panda_geometry.pair_bounds(
            panda_model.link_pose_batch(checked)) < 1e-9))
        monkeypatch.setattr(fcl, 'collide', counted)
        assert world.first_collision(Q, exact=False) == first
        monkeypatch.setattr(fcl, 'collide', original)
        firsts.append(first)
    assert any(f < 0 for f in firsts) and any(f > 0 for f in firsts)
    assert calls < 0.2 * open_checks, (calls, open_checks)


def test_base_on_a_table_is_bounded_once_and_repels_nothing(panda_model, panda_geometry):
    """Show the base (no joint moves it) keeps its contact verdict but adds no proximity.

    Its bounds are measured once per world; the demo's table, 6 cm under it, is within an
    influence distance of 0.1 m, yet no proximity names the base (its force would map to no
    torque), while a table cutting into it makes every configuration collide.
    """
    base = panda_model.link_index('panda_link0')
    below = CollisionWorld(panda_geometry, [box('table', (0.5, 0.0, -0.08), (1.2, 1.2, 0.04))])
    assert list(below.fixed_elements) == list(np.nonzero(
        panda_geometry.element_links == base)[0])
    rng = np.random.default_rng(6)
    for q in rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (10, 7)):
        proximities = below.obstacle_proximities(q, np.array([0.1]))
        assert all(p.link != base for p in proximities)
        gaps = below.broad_phase.obstacle_bounds(panda_model.link_pose_batch(q[None]), 0.1)[0]
        assert 0.0 < gaps[below.fixed_elements].min() < 0.06
    cutting = CollisionWorld(panda_geometry, [box('table', (0.5, 0.0, 0.0), (1.2, 1.2, 0.04))])
    assert all(cutting.in_collision(q) for q in
               rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (5, 7)))


def test_padding_counts_near_configurations_as_collisions(two_link_model, two_link_geometry):
    """Show a configuration 3 mm from a box collides with 5 mm padding and not with 1 mm."""
    # The arm stretched along x reaches x = 2.02 (l1 = l2 = 1, 2 cm end caps); the box face
    # is at x = 2.023.
    world = CollisionWorld(two_link_geometry, [box('wall', (2.123, 0.0, 0.0), (0.2, 1, 1))])
    q = np.zeros(2)
    clearance = world.clearance(q)
    assert 0.0 < clearance < 0.005
    # Padding is the search's (hull) check's; the exact check refuses one.
    assert world.first_collision([q], exact=False, padding=0.005) == 0
    assert world.first_collision([q], exact=False, padding=0.5 * clearance) == -1
    assert world.first_collision([q], exact=False) == -1
    assert world.first_collision([q]) == -1
    with pytest.raises(ValueError, match='padding'):
        world.first_collision([q], padding=0.005)


def test_clearance_over_many_configurations_is_the_smallest_single_one(panda_model,
                                                                       panda_geometry):
    """Show the batched clearance of a path is the minimum of its configurations' ones."""
    world = panda_scene_world(panda_geometry)
    rng = np.random.default_rng(4)
    Q = [q for q in rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (80, 7))
         if not world.in_collision(q)][:40]
    singles = [world.clearance(q) for q in Q]
    assert world.clearance(np.array(Q)) == pytest.approx(min(singles), abs=1e-12)
    assert world.clearance(np.array(Q), chunk=7) == pytest.approx(min(singles), abs=1e-12)
    assert world.clearance(np.array(Q), cutoff=0.5 * min(singles)) == 0.5 * min(singles)


def _count_collision_objects(monkeypatch) -> list:
    """Return a list that records every fcl.CollisionObject built from now on."""
    built = []
    real = fcl.CollisionObject

    def counting(*args):
        built.append(args)
        return real(*args)
    monkeypatch.setattr(fcl, 'CollisionObject', counting)
    return built


def test_queries_and_rebuilt_worlds_build_no_new_fcl_objects(two_link_geometry, monkeypatch):
    """Show point probes and worlds rebuilt from the same obstacles make no CollisionObject.

    python-fcl keeps 32 bytes of every CollisionObject it builds; a node that built one per
    probe and per obstacle and goal grew without bound (23.6 KB per two-link plan).
    """
    obstacles = [box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2)),
                 Obstacle('ball', 'sphere', pose_matrix((1.5, 0.0, 0.0)), radius=0.1)]
    first = CollisionWorld(two_link_geometry, obstacles)
    reference = first.clearance(np.zeros(2))
    for o in range(len(obstacles)):  # an obstacle's object is built when first needed
        first.obstacle_objects[o]
    built = _count_collision_objects(monkeypatch)
    again = CollisionWorld(two_link_geometry, [box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2)),
                                               obstacles[1]])
    assert len(built) == 1  # the world's point probe; the obstacles' objects are reused
    probes = [again.point_proximities(np.array([0.5, y, 0.0]), np.full(2, 0.5))
              for y in (0.2, 0.25, 0.3)]
    assert len(built) == 1
    assert [len(found) for found in probes] == [1, 1, 1]
    assert [found[0][0] for found in probes] == pytest.approx([0.2, 0.15, 0.1], abs=1e-5)
    assert again.clearance(np.zeros(2)) == pytest.approx(reference)
    moved = CollisionWorld(two_link_geometry, [box('b', (0.5, 0.6, 0.0), (0.2, 0.2, 0.2))])
    assert len(built) == 2 and moved.clearance(np.zeros(2)) > reference
    assert len(built) == 3


def test_obstacles_get_fcl_objects_only_when_a_query_needs_one(two_link_geometry, monkeypatch):
    """Show a world of a cloud's many boxes builds FCL objects only for the pairs FCL measures.

    300 boxes, one near the arm: building the world makes none (only its point probe), a
    clearance query those of the few pairs the bounds leave to FCL.
    """
    rng = np.random.default_rng(5)
    far = [box(f'far{i}', tuple(rng.uniform(3.0, 4.0, 3)), (0.02, 0.03, 0.04))
           for i in range(299)]
    obstacles = far + [box('near', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2))]
    built = _count_collision_objects(monkeypatch)
    world = CollisionWorld(two_link_geometry, obstacles)
    assert len(built) == 1
    near = CollisionWorld(two_link_geometry, obstacles[-1:])
    assert world.clearance(np.zeros(2)) == pytest.approx(near.clearance(np.zeros(2)))
    assert 2 <= len(built) <= 4
