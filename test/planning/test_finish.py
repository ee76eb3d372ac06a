# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.finish: shortcuts keep validity and clearance, detours repair."""

import numpy as np

from conftest import config_path, PANDA_READY
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.budget import Budget
from workspace_pf_planner.planning.field import PotentialField
from workspace_pf_planner.planning.finish import shortcut_path, verify_and_repair
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.planning.search import Search
from workspace_pf_planner.planning.timing import segment_duration, time_parameterize

from .support import panda_scene_planner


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
    search = Search(planner.motion, planner.tool_points,
                    PotentialField(planner.world, params, q_b), q_b, Budget(params),
                    np.random.default_rng(0))
    path, valid = verify_and_repair(search, np.array([q_a, q_b]), detour_time=5.0,
                                    replan=False)
    assert valid and search.stats['repairs'] == 1
    assert len(path) == 3
    np.testing.assert_array_equal(path[[0, -1]], [q_a, q_b])
    assert planner.path_valid(path) == (True, -1)


def test_shortcut_clearance_is_kept_by_the_shortened_path():
    """Show a larger shortcut_clearance gives a shortened Panda path that keeps it."""
    for clearance in (0.005, 0.03):
        planner, start, goal = panda_scene_planner(shortcut_clearance=clearance)
        result = planner.plan(start, goal)
        assert result.status == 'reached', result.message
        # The demo's descent passes more than 3 cm from the post: all of the path keeps it,
        # the blends of the executed motion too (at their samples; the bound subtracts half
        # of collision_resolution for the motion between them).
        assert result.min_clearance >= clearance - 0.5 * planner.params.collision_resolution


def test_shortcut_straightens_free_path_and_keeps_ends():
    """Show a jagged path in free space shortcuts to a straight move with the same ends."""
    rng = np.random.default_rng(0)
    path = np.linspace(0, 1, 40)[:, None] * np.array([1.0, 2.0]) + rng.normal(
        scale=0.05, size=(40, 2))
    out = shortcut_path(path, lambda a, b: True, 50, np.random.default_rng(0))
    assert len(out) == 2
    np.testing.assert_allclose(out[0], path[0])
    np.testing.assert_allclose(out[-1], path[-1])


def _misses_the_wall(a, b):
    """Return True when the straight move a -> b does not cross the wall x = 0.5, |y| < 1."""
    for s in np.linspace(0.0, 1.0, 101):
        q = a + s * (b - a)
        if abs(q[0] - 0.5) < 0.02 and abs(q[1]) < 1.0:
            return False
    return True


def test_shortcut_respects_validity():
    """Show every shortcut segment is one the validity check accepted, around a wall."""
    # A detour around the wall x = 0.5, |y| < 1 (a straight move may not cross it).
    path = np.array([[0.0, 0.0], [0.0, 1.5], [0.5, 1.5], [1.0, 1.5], [1.0, 0.0]])

    valid = _misses_the_wall

    out = shortcut_path(path, valid, 100, np.random.default_rng(0))
    np.testing.assert_allclose(out[0], path[0])
    np.testing.assert_allclose(out[-1], path[-1])
    for a, b in zip(out[:-1], out[1:]):
        assert valid(a, b)
    length = np.linalg.norm(np.diff(out, axis=0), axis=1).sum()
    assert length <= np.linalg.norm(np.diff(path, axis=0), axis=1).sum() + 1e-12


def test_duration_cost_keeps_shortcuts_that_save_time():
    """Show shortcuts judged by duration never give a slower trajectory than the greedy pass.

    Around a wall, random shortcuts by joint-space length add waypoints (each a stop of the
    rest-to-rest timing); judged by ``segment_duration`` they are taken only when faster.
    """
    path = np.array([[0.0, 0.0], [0.0, 1.5], [0.5, 1.5], [1.0, 1.5], [1.0, 0.0]])
    path = np.vstack([np.linspace(a, b, 10, endpoint=False) for a, b in zip(path[:-1], path[1:])]
                     + [path[-1:]])

    valid = _misses_the_wall

    velocity, acceleration = np.array([1.0, 1.0]), 2.0

    def duration(p):
        return time_parameterize(p, velocity, acceleration, 0.01).duration

    greedy = shortcut_path(path, valid, 0, np.random.default_rng(0))
    for seed in range(5):
        timed = shortcut_path(path, valid, 100, np.random.default_rng(seed), None,
                              lambda a, b: segment_duration(a, b, velocity, acceleration))
        assert duration(timed) <= duration(greedy) + 1e-12
        for a, b in zip(timed[:-1], timed[1:]):
            assert valid(a, b)
