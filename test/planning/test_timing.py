# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.timing: timing keeps the path and the limits."""

import numpy as np
import pytest

from workspace_pf_planner.planning.timing import segment_duration, time_parameterize


def _on_segments(path, q, tolerance=1e-9):
    """Return True when ``q`` lies on one of the straight segments of ``path``."""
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


def test_segment_duration_matches_the_timed_trajectory():
    """Show segment_duration is the duration time_parameterize gives one segment."""
    velocity = np.array([1.0, 0.5, 2.0])
    for q_b in ([0.1, 0.0, 0.0], [2.0, -1.0, 0.3], [0.0, 0.0, 0.0]):
        q_a, q_b = np.zeros(3), np.array(q_b)
        expected = time_parameterize(np.array([q_a, q_b]), velocity, 1.5, 0.01).duration
        assert segment_duration(q_a, q_b, velocity, 1.5) == pytest.approx(expected)
