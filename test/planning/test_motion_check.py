# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.motion_check: the search's check and the verification."""

import numpy as np
import pytest

from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.model.transforms import pose_matrix

from .support import panda_scene_planner, two_link_planner_with


def test_rigorous_check_finds_a_plate_the_search_steps_over():
    """Show conservative advancement catches a 2 mm plate between two free configurations."""
    def plate(angle):
        # A thin wall along the ray at ``angle``, 1.2-1.8 m from the base.
        centre = 1.5 * np.array([np.cos(angle), np.sin(angle), 0.0])
        return Obstacle('plate', 'box', pose_matrix(centre, (0, 0, np.sin(angle / 2),
                                                             np.cos(angle / 2))),
                        size=(0.6, 0.002, 1.0))
    planner = two_link_planner_with([plate(0.75)])
    q_a, q_b = np.array([0.6, 0.0]), np.array([0.9, 0.0])
    assert not planner.world.in_collision(q_a) and not planner.world.in_collision(q_b)
    assert planner.world.in_collision(np.array([0.75, 0.0]))
    # Search samples about 20 cm of arm-tip motion apart step over the plate; the
    # verification does not.
    assert planner.motion.search_motion_valid(q_a, q_b, 0.25)
    assert not planner.motion.verified_motion_valid(q_a, q_b, 0.005)
    # With the plate beyond the motion's end, the same motion is verified.
    assert two_link_planner_with([plate(1.2)]).motion.verified_motion_valid(q_a, q_b, 0.005)


def test_polyline_check_refuses_a_chord_through_a_plate_between_free_samples():
    """Show the fast check refuses a chord through a plate though every sample is free."""
    plate = Obstacle('plate', 'box',
                     pose_matrix(1.5 * np.array([np.cos(0.75), np.sin(0.75), 0.0]),
                                 (0, 0, np.sin(0.375), np.cos(0.375))),
                     size=(0.6, 0.002, 1.0))
    planner = two_link_planner_with([plate])
    Q = np.array([[0.5, 0.0], [0.55, 0.01], [0.6, 0.0], [0.9, 0.0], [0.95, 0.01]])
    # A check of the samples alone finds nothing.
    assert planner.world.first_collision(Q, exact=True) < 0
    assert planner.motion.first_unverified(Q) == 3
    # Beyond the samples' reach the plate is not in the way: every chord is proven free.
    assert two_link_planner_with([]).motion.first_unverified(Q) == -1


def per_pair_first_unverified(motion, Q):
    """Return the first row whose chord ``verified_motion_valid`` refuses, pair by pair."""
    for i in range(1, len(Q)):
        if not motion.model.within_limits(Q[i]) or \
                not motion.verified_motion_valid(Q[i - 1], Q[i],
                                                 motion.params.collision_resolution):
            return i
    return -1


@pytest.mark.slow
def test_polyline_check_agrees_with_the_per_pair_check_on_panda_samples():
    """Show the fast check's verdicts are those of the per-pair check on dense Panda arcs.

    Curved arcs of 0.01 rad steps from free configurations, towards random ones: both
    verdicts must occur, and the refused row must be the same.
    """
    planner, start, goal = panda_scene_planner()
    model, world, motion = planner.model, planner.world, planner.motion
    rng = np.random.default_rng(5)
    verdicts = []
    while len(verdicts) < 12:
        q = rng.uniform(model.lower_limits, model.upper_limits)
        if world.in_collision(q):
            continue
        target = rng.uniform(model.lower_limits, model.upper_limits)
        rows = int(np.ceil((0.5 * np.abs(target - q).max() + 0.3 * np.pi) / 0.01)) + 1
        s = np.linspace(0.0, 1.0, rows)[:, None]
        bend = np.sin(np.pi * s) * rng.uniform(-0.3, 0.3, model.dof)
        Q = q + 0.5 * s * (target - q) + bend
        assert np.abs(np.diff(Q, axis=0)).max() <= 0.01  # the executed samples' spacing
        fast = motion.first_unverified(Q)
        assert fast == per_pair_first_unverified(motion, Q)
        verdicts.append(fast < 0)
    assert 0 < sum(verdicts) < len(verdicts)


@pytest.mark.slow
def test_motion_clearance_bounds_the_clearance_along_the_motion():
    """Show the clearance bound lies below the dense clearance and above refining it all."""
    planner, start, goal = panda_scene_planner()
    model, world, motion = planner.model, planner.world, planner.motion
    resolution = motion.params.collision_resolution
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 4:
        q = rng.uniform(model.lower_limits, model.upper_limits)
        s = np.linspace(0.0, 1.0, 40)[:, None]
        Q = q + 0.3 * s * rng.uniform(-1.0, 1.0, model.dof) + \
            np.sin(np.pi * s) * rng.uniform(-0.2, 0.2, model.dof)
        dense = np.vstack([a + np.linspace(0.0, 1.0, 30)[:, None] * (b - a)
                           for a, b in zip(Q[:-1], Q[1:])])
        exact = world.clearance(dense, exact=True)
        if not 0.0 < exact < 0.2:
            continue  # touching, or too far for the bound to matter
        checked += 1
        bound = motion.motion_clearance(Q)
        assert bound <= exact
        # Every chord refined to the resolution: the bound may only be tighter.
        rows = [a + np.outer(np.arange(k + 1) / k, b - a) for a, b, k in
                ((a, b, max(1, int(np.ceil(np.abs(b - a) @ motion.lever_arms / resolution))))
                 for a, b in zip(Q[:-1], Q[1:]))]
        assert bound >= world.clearance(np.vstack(rows), exact=False) - 0.5 * resolution


def test_executed_blends_keep_a_share_of_a_close_corner_clearance():
    """Show a blend of a corner closer than shortcut_clearance passes, a wide one not."""
    from workspace_pf_planner.execution.timing import BlendedPath
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.2]])
    # A ball inside the corner (found by a seeded search around the tool at the corner).
    ball = Obstacle('ball', 'sphere', pose_matrix([1.343, 1.61, 0.0]), radius=0.02)
    planner = two_link_planner_with([ball], shortcut_clearance=0.5)
    world = planner.world
    corner = world.clearance(path[1], exact=False)
    assert 0.0 < corner < planner.params.shortcut_clearance
    assert planner.motion.path_valid(path)[0]

    def stretch(radius):
        blended = BlendedPath(path, np.array([0.0, radius, 0.0]))
        _, begin, end = blended.blend_intervals[0]
        return blended(np.linspace(begin - 0.01, end + 0.01, 40))
    check = planner.motion.executed_check(path)
    small = stretch(0.02)
    assert world.clearance(small, exact=False) >= 0.5 * corner
    # The corner itself is closer than shortcut_clearance: only the share makes it blendable.
    assert planner.motion.first_unsafe_executed(small, 0.5) >= 0
    assert check(small) == -1
    # The wide blend keeps clear of the ball, but not half the corner's clearance.
    wide = stretch(0.5)
    assert 0.0 < world.clearance(wide, exact=False) < 0.5 * corner
    assert check(wide) >= 0
