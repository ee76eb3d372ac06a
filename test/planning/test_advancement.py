# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.advancement: conservative advancement never skips a contact."""

import numpy as np
import pytest

from .support import panda_scene_planner


@pytest.mark.slow
def test_safe_fraction_is_free_of_contact():
    """Show the advancement step never skips a contact: dense samples up to it are free."""
    planner, start, goal = panda_scene_planner()
    model, world = planner.model, planner.world
    rng = np.random.default_rng(11)
    steps_checked = 0
    while steps_checked < 25:
        q = rng.uniform(model.lower_limits, model.upper_limits)
        if world.in_collision(q):
            continue
        delta = rng.uniform(model.lower_limits, model.upper_limits) - q
        fraction = planner.motion.verifier.safe_fraction(q, delta, 1.0)
        if fraction <= 0.0:
            continue
        steps_checked += 1
        reach = min(fraction, 1.0)
        clearance = [world.clearance(q + s * delta, exact=True)
                     for s in np.linspace(0.0, reach, 40)]
        assert min(clearance) > 0.0
        assert not any(world.in_collision(q + s * delta) for s in np.linspace(0.0, reach, 40))


@pytest.mark.slow
def test_batched_certification_agrees_with_stepwise_advancement():
    """Show the rigorous check's batched bounds give the verdicts of one step at a time.

    Stretches the batch certifies (none left to step through) must be free at dense
    samples; both verdicts must occur, and some motions must be certified by the batch
    alone while others need steps.
    """
    planner, start, goal = panda_scene_planner()
    model, world = planner.model, planner.world
    rng = np.random.default_rng(12)
    verdicts, alone = [], 0
    while len(verdicts) < 30:
        q_a = rng.uniform(model.lower_limits, model.upper_limits)
        if world.in_collision(q_a):
            continue
        delta = 0.4 * (rng.uniform(model.lower_limits, model.upper_limits) - q_a)
        total = float(np.abs(delta) @ planner.motion.lever_arms)
        stepwise = planner.motion.verifier.advance(q_a, delta, total, 0.005, 0.0, 1.0)
        assert planner.motion.verified_motion_valid(q_a, q_a + delta, 0.005) == stepwise
        verdicts.append(stepwise)
        if not planner.motion.verifier.uncertified(q_a, delta, total):
            alone += 1
            assert world.clearance(q_a + np.linspace(0.0, 1.0, 60)[:, None] * delta) > 0.0
    assert 0 < sum(verdicts) < len(verdicts)
    assert 0 < alone < len(verdicts)


def test_link_pairs_ignore_the_joints_that_carry_both():
    """Show joints above both links of a pair do not count toward closing their distance."""
    planner, _, _ = panda_scene_planner()
    model, robot = planner.model, planner.world.robot
    links_a = robot.element_links[robot.self_element_pairs[0]]
    links_b = robot.element_links[robot.self_element_pairs[1]]
    names = [(model.link_names[a], model.link_names[b]) for a, b in zip(links_a, links_b)]
    pair = names.index(('panda_link5', 'panda_link7'))
    # Joints 1-5 carry links 5 and 7 together; joints 6 and 7 move link 7 only.
    np.testing.assert_array_equal(planner.motion.verifier.pair_joints[pair], [0, 0, 0, 0, 0, 1, 1])


@pytest.mark.slow
def test_safe_fraction_looks_near_first_and_finds_the_same_step(monkeypatch):
    """Show the short horizons give the step of one look out to the motion's end.

    Among a wall of a thousand small boxes (a sensed surface), each step is first sought
    among the pairs near the arm; the fractions must equal those of a single look at every
    pair the whole motion could close, and beside the wall most looks must stay near.
    """
    from workspace_pf_planner.collision.robot_geometry import RobotGeometry
    from workspace_pf_planner.collision.shapes import Obstacle
    from workspace_pf_planner.collision.world import CollisionWorld
    from workspace_pf_planner.model.transforms import pose_matrix
    from workspace_pf_planner.planning import advancement
    from workspace_pf_planner.planning.advancement import MotionVerifier

    planner, _, _ = panda_scene_planner()
    model = planner.model
    wall = [Obstacle(f'cell/{i}/{j}', 'box', pose_matrix((0.55, -0.5 + 0.025 * i, 0.025 * j)),
                     size=(0.02, 0.02, 0.02)) for i in range(40) for j in range(30)]
    world = CollisionWorld(RobotGeometry(model), wall)
    verifier = MotionVerifier(world)
    horizons = []
    closing_bounds = verifier.closing_bounds

    def counted(q, reach):
        horizons.append(float(np.max(reach)))
        return closing_bounds(q, reach)
    monkeypatch.setattr(verifier, 'closing_bounds', counted)
    rng = np.random.default_rng(13)
    compared = near = 0
    while compared < 40:
        q = rng.uniform(model.lower_limits, model.upper_limits)
        if not 0.005 < world.clearance(q, cutoff=0.05) < 0.05:
            continue
        delta = 0.2 * (rng.uniform(model.lower_limits, model.upper_limits) - q)
        horizons.clear()
        stepped = verifier.safe_fraction(q, delta, 1.0)
        near += len(horizons) == 1
        monkeypatch.setattr(advancement, 'FIRST_HORIZON', np.inf)
        assert verifier.safe_fraction(q, delta, 1.0) == stepped
        monkeypatch.setattr(advancement, 'FIRST_HORIZON', 0.02)
        compared += 1
    assert near >= 10
