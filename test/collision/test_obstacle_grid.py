# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of kernels.obstacle_grid and of the checks that look obstacles up in it."""

import numpy as np
import pytest

from conftest import PANDA_READY
from workspace_pf_planner import kernels
from workspace_pf_planner.collision.broad_phase import (bounding_boxes, kernel_obstacle_arrays,
                                                        obstacle_grid)
from workspace_pf_planner.collision.shapes import Obstacle, obstacle_bounds
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.field import PotentialField
from workspace_pf_planner.planning.advancement import CERTIFY_SPACING, MotionVerifier


def test_grid_lists_every_obstacle_within_reach_once():
    """Show a query lists each obstacle whose bounding sphere comes within the reach, once."""
    rng = np.random.default_rng(0)
    centres = rng.uniform(-1.0, 1.0, (2000, 3))
    radii = np.where(rng.random(2000) < 0.01, rng.uniform(0.3, 1.0, 2000),
                     rng.uniform(0.005, 0.08, 2000))
    grid = obstacle_grid(centres, radii, 0.25)
    stamp = np.full(len(radii), -1, dtype=np.int64)
    listed = np.empty(len(radii), dtype=np.int64)
    for mark in range(300):
        point = rng.uniform(-1.4, 1.4, 3)
        reach = rng.uniform(0.0, 0.4)
        count = kernels.grid_candidates(grid, *point, reach, stamp, mark, listed)
        found = listed[:count]
        assert len(set(found.tolist())) == count
        within = np.flatnonzero(np.linalg.norm(centres - point, axis=1) - radii < reach)
        assert set(within.tolist()) <= set(found.tolist())
        assert count < len(radii)  # the grid leaves the far ones out


def test_grid_lists_every_shape_within_reach_and_leaves_out_far_slabs():
    """Show the grid lists each box or cylinder whose surface comes within the reach.

    Turned thin slabs and cylinders, some a metre long: a query beside a slab's face, inside
    its bounding sphere but farther than the reach from the slab, does not list it.
    """
    rng = np.random.default_rng(3)
    obstacles = []
    for i in range(400):
        axis = rng.normal(size=3)
        angle = rng.uniform(0.0, np.pi)
        quaternion = (*(np.sin(0.5 * angle) * axis / np.linalg.norm(axis)),
                      np.cos(0.5 * angle))
        T = pose_matrix(rng.uniform(-1.0, 1.0, 3), quaternion)
        if i % 2:
            obstacles.append(Obstacle(f'c{i}', 'cylinder', T, radius=rng.uniform(0.01, 0.1),
                                      length=rng.uniform(0.02, 1.0)))
        else:
            size = (rng.uniform(0.05, 1.0), rng.uniform(0.05, 1.0), 0.01)
            obstacles.append(Obstacle(f'b{i}', 'box', T, size=size))
    centres, radii = obstacle_bounds(obstacles)
    active = np.arange(len(obstacles))
    arrays = kernels.Obstacles(*kernel_obstacle_arrays(obstacles, active), centres, radii)
    grid = obstacle_grid(centres, radii, 0.25, boxes=bounding_boxes(arrays))
    stamp = np.full(len(obstacles), -1, dtype=np.int64)
    listed = np.empty(len(obstacles), dtype=np.int64)
    within_spheres = found_total = 0
    for mark in range(300):
        point = rng.uniform(-1.4, 1.4, 3)
        reach = rng.uniform(0.0, 0.3)
        count = kernels.grid_candidates(grid, *point, reach, stamp, mark, listed)
        found = set(listed[:count].tolist())
        assert len(found) == count
        distances = np.array([_distance(item, point) for item in obstacles])
        assert set(np.flatnonzero(distances <= reach).tolist()) <= found
        within_spheres += int(np.count_nonzero(
            np.linalg.norm(centres - point, axis=1) - radii < reach))
        found_total += count
    # The spheres of the long thin shapes would list more (turned every way, their boxes
    # are still large: a slab lined up with the axes, as a cloud's, is far tighter).
    assert found_total < 0.75 * within_spheres


def _distance(obstacle, point):
    """Return the distance of a point (3,) to a box or cylinder obstacle (0 inside)."""
    T = obstacle.T_world_obstacle
    local = T[:3, :3].T @ (point - T[:3, 3])
    if obstacle.kind == 'box':
        gaps = np.abs(local) - 0.5 * np.asarray(obstacle.size)
    else:
        gaps = np.array([np.hypot(local[0], local[1]) - obstacle.radius,
                         abs(local[2]) - 0.5 * obstacle.length])
    return float(np.linalg.norm(np.maximum(gaps, 0.0)))


def _cloud_world(panda_geometry, large):
    """Return a world of 600 small boxes around the ready Panda.

    Its obstacle grid lists obstacles over ``large`` apart (negative: every obstacle listed
    apart, which is a look at all of them).
    """
    rng = np.random.default_rng(1)
    boxes = [Obstacle(f'b{i}', 'box', pose_matrix(rng.uniform([-0.6, -0.6, 0.0],
                                                              [0.8, 0.6, 1.1])),
                      size=tuple(rng.uniform(0.01, 0.06, 3))) for i in range(600)]
    world = CollisionWorld(panda_geometry, boxes)
    phase = world.broad_phase
    phase.grid = obstacle_grid(phase.active_centres, phase.active_radii, large)
    return world


def test_checks_through_the_grid_give_what_every_obstacle_gives(panda_geometry):
    """Show the proofs, the search's check and the field are the same with and without the grid.

    One world looks obstacles up in its grid, the other at all of them (every obstacle
    listed apart), on the same motions among 600 small boxes.
    """
    gridded, every = _cloud_world(panda_geometry, 0.25), _cloud_world(panda_geometry, -1.0)
    assert len(gridded.broad_phase.grid.members) and not len(every.broad_phase.grid.members)
    rng = np.random.default_rng(2)
    ready = np.array(PANDA_READY)
    opened, touching = 0, 0
    for _ in range(6):
        q_a, q_b = ready + rng.uniform(-0.5, 0.5, 7), ready + rng.uniform(-0.5, 0.5, 7)
        Q = q_a + np.linspace(0.0, 1.0, 40)[:, None] * (q_b - q_a)
        results = []
        for world in (gridded, every):
            verifier = MotionVerifier(world)
            poses, levers = verifier.frames(Q)
            speed, growth = verifier.closing_terms(levers, np.abs(q_b - q_a)[None] / 39)
            entries, fractions = world.broad_phase.open_entries(
                poses, CERTIFY_SPACING, speed, growth[:1], 0.8, 1.0 / 39)
            magnitudes = np.abs(np.diff(Q, axis=0))
            chords = world.broad_phase.open_chords(
                poses, CERTIFY_SPACING, verifier.closing_terms(levers[:-1], magnitudes),
                verifier.closing_terms(levers[1:], magnitudes), 0.8)
            results.append((entries, fractions, set(zip(*(c.tolist() for c in chords))),
                            verifier.certified_chords(Q),
                            world.first_collision(Q, exact=False, padding=0.02)))
        (e1, f1, c1, p1, k1), (e2, f2, c2, p2, k2) = results
        np.testing.assert_array_equal(e1, e2)
        np.testing.assert_array_equal(f1, f2)
        assert c1 == c2 and (p1 == p2).all() and k1 == k2
        # The field: the repulsion of every sphere within its influence distance.
        fields = [PotentialField(world, PlannerParameters(), q_b).evaluate(q_a)
                  for world in (gridded, every)]
        np.testing.assert_allclose(fields[0].torque, fields[1].torque, rtol=1e-12, atol=1e-12)
        assert fields[0].potential == pytest.approx(fields[1].potential, rel=1e-12)
        assert fields[0].touching == fields[1].touching
        opened += len(e1) + len(c1)
        touching += k1 >= 0
    # The motions come near enough to boxes for some pairs to stay open and some to touch.
    assert opened and touching
