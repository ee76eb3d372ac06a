# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of trajectory: shortcutting keeps validity, timing keeps the path and the limits."""

import numpy as np
import pytest

from workspace_pf_planner.trajectory import segment_duration, shortcut_path, time_parameterize


def _on_segments(path, q, tolerance=1e-9):
    """True when ``q`` lies on one of the straight segments of ``path``."""
    for a, b in zip(path[:-1], path[1:]):
        d = b - a
        s = float(np.clip((q - a) @ d / (d @ d), 0.0, 1.0)) if d @ d > 0 else 0.0
        if np.linalg.norm(a + s * d - q) < tolerance:
            return True
    return False


def test_timing_respects_limits_and_stays_on_path():
    """Show times increase, velocities and accelerations obey limits, points lie on the path."""
    rng = np.random.default_rng(0)
    path = np.cumsum(rng.normal(scale=0.3, size=(6, 3)), axis=0)
    v_max = np.array([1.0, 0.5, 2.0])
    a_max, dt = 2.0, 0.02
    traj = time_parameterize(path, v_max, a_max, dt)
    assert traj.times[0] == 0.0
    assert np.all(np.diff(traj.times) > 0.0)
    assert np.all(np.diff(traj.times) <= dt + 1e-12)
    np.testing.assert_allclose(traj.positions[0], path[0])
    np.testing.assert_allclose(traj.positions[-1], path[-1])
    np.testing.assert_allclose(traj.velocities[0], 0.0)
    np.testing.assert_allclose(traj.velocities[-1], 0.0)
    assert np.all(np.abs(traj.velocities) <= v_max + 1e-9)
    for q in traj.positions:
        assert _on_segments(path, q)
    # Velocities are consistent with positions, and accelerations bounded (differences).
    accelerations = np.diff(traj.velocities, axis=0) / np.diff(traj.times)[:, None]
    assert np.all(np.abs(accelerations) <= a_max * (1 + 1e-6) + 1e-9)
    # Every waypoint is passed, at rest.
    for q in path:
        hits = np.nonzero(np.linalg.norm(traj.positions - q, axis=1) < 1e-12)[0]
        assert len(hits) >= 1
        np.testing.assert_allclose(traj.velocities[hits[0]], 0.0)


def test_timing_duration_of_one_trapezoid():
    """Show a single long move takes L/v + v/a (trapezoid) and a short one 2 sqrt(L/a)."""
    long_move = np.array([[0.0], [2.0]])
    traj = time_parameterize(long_move, np.array([1.0]), 2.0, 0.01)
    assert traj.duration == pytest.approx(2.0 / 1.0 + 1.0 / 2.0)
    assert np.max(traj.velocities) == pytest.approx(1.0)
    short_move = np.array([[0.0], [0.1]])
    traj = time_parameterize(short_move, np.array([1.0]), 2.0, 0.01)
    assert traj.duration == pytest.approx(2 * np.sqrt(0.1 / 2.0))
    assert np.max(traj.velocities) < 1.0


def test_timing_skips_repeated_waypoints():
    """Show duplicate waypoints add no time and no repeated timestamps."""
    path = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.0], [0.5, 0.5]])
    traj = time_parameterize(path, np.ones(2), 1.0, 0.05)
    assert np.all(np.diff(traj.times) > 0.0)
    single = time_parameterize(path[:2], np.ones(2), 1.0, 0.05)
    assert traj.duration == pytest.approx(2 * single.duration)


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
    """True when the straight move a -> b does not cross the wall x = 0.5, |y| < 1."""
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


def test_segment_duration_matches_the_timed_trajectory():
    """Show segment_duration is the duration time_parameterize gives one segment."""
    velocity = np.array([1.0, 0.5, 2.0])
    for q_b in ([0.1, 0.0, 0.0], [2.0, -1.0, 0.3], [0.0, 0.0, 0.0]):
        q_a, q_b = np.zeros(3), np.array(q_b)
        expected = time_parameterize(np.array([q_a, q_b]), velocity, 1.5, 0.01).duration
        assert segment_duration(q_a, q_b, velocity, 1.5) == pytest.approx(expected)
