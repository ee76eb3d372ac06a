# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of execution.timing and execution.limits: smooth, limited, verified trajectories."""

import numpy as np
import pytest

from conftest import PANDA_READY
from workspace_pf_planner import kernels
from workspace_pf_planner.exceptions import ParameterError
from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.execution.timing import (
    _blend_radii, _gridpoints, _taper, _TimeLaw, _toppra_law, BlendedPath, count_stops,
    smooth_trajectory, time_optimal_duration, TrajectoryVerificationError)
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.planning.timing import time_parameterize

STEP = 1e-3  # [s] sampling of the executed spline for the finite differences


def _executed(result):
    """Return positions, velocities, accelerations, jerks of the controller's motion."""
    ts = np.arange(0.0, result.duration + 0.2, STEP)
    q, v, a = result.trajectory.sample_many(ts, result.start)
    return q, v, a, np.diff(a, axis=0) / STEP


def _panda_path(panda_model):
    """Return a five-waypoint Panda path around the ready pose (seeded)."""
    rng = np.random.default_rng(0)
    ready = np.array(PANDA_READY)
    path = [ready] + [ready + rng.uniform(-0.6, 0.6, 7) for _ in range(3)] + [ready + 0.5]
    return np.clip(np.array(path), panda_model.lower_limits + 0.1,
                   panda_model.upper_limits - 0.1)


def _dense_polyline(path, step=0.005):
    """Return configurations along the straight segments, at most ``step`` apart."""
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        count = int(np.ceil(np.abs(b - a).max() / step))
        out.extend(a + np.outer(np.arange(1, count + 1) / count, b - a))
    return np.array(out)


def test_limits_broadcast_scalars_and_refuse_bad_values():
    """Show scalars broadcast to every joint and a wrong count or a non-positive value fail."""
    limits = JointLimits.from_parameters([2.0, 4.0, 1.0], 0.5, 3.0, [10.0, 20.0, 30.0])
    assert np.allclose(limits.velocity, [1.0, 2.0, 0.5])
    assert np.allclose(limits.acceleration, 3.0) and limits.dof == 3
    with pytest.raises(ParameterError):
        JointLimits.from_parameters([2.0, 4.0, 1.0], 0.5, [1.0, 2.0], 10.0)
    with pytest.raises(ParameterError):
        JointLimits([1.0, 1.0], [1.0, -1.0], [1.0, 1.0])
    with pytest.raises(ParameterError):
        JointLimits.from_parameters([1.0], 1.5, 1.0, 1.0)
    with pytest.raises(ValueError):
        limits.velocity[0] = 5.0


def test_blended_path_is_c2_and_straight_off_the_corners():
    """Show a blend joins its segments with matching tangent and zero curvature."""
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    blended = BlendedPath(path, np.array([0.0, 0.3, 0.0]))
    _, begin, end = blended.blend_intervals[0]
    for s in (begin, end):
        before, after = blended(np.array([s - 1e-9, s + 1e-9]), 1)
        assert np.allclose(before, after, atol=1e-6)
        assert np.allclose(blended(np.array([s - 1e-9, s + 1e-9]), 2), 0.0, atol=1e-6)
    assert np.allclose(blended(np.array([0.5 * begin]))[0], [0.5 * begin, 0.0])


def test_panda_path_smooth_within_limits_and_faster_than_rest_to_rest(panda_model):
    """Show the executed splines keep every limit, never stop inside, beat rest-to-rest."""
    path = _panda_path(panda_model)
    limits = JointLimits.from_parameters(panda_model.velocity_limits, 0.5, 2.0, 40.0)
    checked = []

    def free(Q):
        checked.append(len(Q))
        assert np.abs(np.diff(Q, axis=0)).max() <= 0.01 + 1e-12
        return -1

    result = smooth_trajectory(path, limits, free)
    # Only the stretches off the verified segments are checked again: the blends.
    assert 0 < sum(checked) < len(result.samples)
    q, v, a, j = _executed(result)
    assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-6))
    assert np.all(np.abs(a) <= limits.acceleration * (1 + 1e-6))
    assert np.all(np.abs(j) <= limits.jerk * (1 + 1e-6))
    assert np.allclose(v[[0, -1]], 0.0) and np.allclose(a[[0, -1]], 0.0)
    assert np.allclose(q[0], path[0]) and np.allclose(q[-1], path[-1])
    assert count_stops(v) == 0 and result.rests == ()
    assert 0.0 < result.max_deviation <= 0.1 + 1e-6
    old = time_parameterize(path, limits.velocity, 2.0, 0.05)
    assert result.duration < 0.95 * old.duration
    assert np.all(np.diff(result.trajectory.times) > 0.0) and result.trajectory.times[0] > 0.0


def test_straight_motion_close_to_time_optimal(panda_model):
    """Show a straight move keeps its limits within 4.5 % of toppra's time-optimal duration.

    The jerk window costs duration only at the ends, where it is narrow: the law's first and
    last steps of acceleration need no more.
    """
    ready = np.array(PANDA_READY)
    path = np.array([ready, ready + np.array([1.5, -0.8, 0.6, 0.9, -1.2, 0.7, 1.0])])
    path = np.clip(path, panda_model.lower_limits + 0.1, panda_model.upper_limits - 0.1)
    limits = JointLimits.from_parameters(panda_model.velocity_limits, 0.5, 2.0, 50.0)
    result = smooth_trajectory(path, limits, lambda Q: -1)
    _, v, a, j = _executed(result)
    assert np.all(np.abs(v) <= limits.velocity * (1 + 1e-6))
    assert np.all(np.abs(a) <= limits.acceleration * (1 + 1e-6))
    assert np.all(np.abs(j) <= limits.jerk * (1 + 1e-6))
    optimal = time_optimal_duration(path, result.blend_radii, limits)
    assert optimal < result.duration < 1.045 * optimal


def test_compiled_time_optimal_law_is_toppras():
    """Show the compiled TOPP-RA gives toppra's path speeds, within the limits, on blended paths.

    Random Panda-sized polylines with blends; both at the full limits, on the same grid.
    """
    rng = np.random.default_rng(3)
    limits = JointLimits.from_parameters(np.array([2.175] * 4 + [2.61] * 3), 0.5, 2.0, 50.0)
    for _ in range(12):
        path = np.cumsum(rng.normal(size=(int(rng.integers(2, 7)), 7))
                         * rng.uniform(0.05, 1.0), axis=0)
        geometry = BlendedPath(path, _blend_radii(path, 0.1))
        grid = _gridpoints(geometry, 0.02)
        first, second = geometry(grid, 1), geometry(grid, 2)
        speed = np.min(limits.velocity / np.abs(first), axis=1)
        x = kernels.time_optimal_squared_speeds(kernels.PathConstraints(
            first, second, np.diff(grid), limits.acceleration, np.minimum(speed, 1e9) ** 2))
        reference = _toppra_law(geometry, limits, grid)
        np.testing.assert_allclose(np.sqrt(x), reference.sd, rtol=1e-5, atol=1e-6)
        u = np.diff(x) / (2.0 * np.diff(grid))
        for end in (slice(None, -1), slice(1, None)):  # both ends of every interval
            acceleration = first[end] * u[:, None] + second[end] * x[end, None]
            assert np.all(np.abs(acceleration) <= limits.acceleration * (1.0 + 1e-9))
        assert np.all(np.abs(first) * np.sqrt(x)[:, None] <= limits.velocity * (1.0 + 1e-9))
        assert x[0] == x[-1] == 0.0


def test_tapered_window_derivatives_are_exact():
    """Show the tapered window's path velocity and acceleration are those of its positions."""
    law = _TimeLaw(np.linspace(0.0, 2.0, 41), np.concatenate(
        ([0.0], np.minimum(1.0, np.sqrt(np.linspace(0.05, 1.95, 39) * 4.0)), [0.0])))
    duration = law.duration + 0.05
    t = np.linspace(0.0, duration, 20001)
    width, rate, curve = _taper(t, duration, 0.12, 0.05)
    s, sd, sdd = law.tapered(t - 0.025, width, rate, curve)
    assert np.isclose(s[0], 0.0, atol=1e-12) and np.isclose(s[-1], 2.0, atol=1e-12)
    assert np.isclose(width[0], 0.05) and np.isclose(width[len(t) // 2], 0.12)
    h = t[1] - t[0]
    assert np.allclose(np.gradient(s, h)[1:-1], sd[1:-1], atol=1e-3)
    assert np.allclose(np.gradient(sd, h)[2:-2], sdd[2:-2], atol=0.05)


def test_low_jerk_limit_is_kept(two_link_model):
    """Show a jerk limit far below what the acceleration steps would need is kept."""
    path = np.array([[0.0, 0.0], [1.0, 0.3], [0.2, 1.0], [1.0, 1.5]])
    limits = JointLimits.from_parameters(two_link_model.velocity_limits, 1.0, 3.0, 5.0)
    result = smooth_trajectory(path, limits, lambda Q: -1)
    _, v, a, j = _executed(result)
    assert np.all(np.abs(j) <= limits.jerk * (1 + 1e-6))
    assert np.all(np.abs(a) <= limits.acceleration * (1 + 1e-6))
    assert count_stops(v) == 0


def test_corner_cut_through_an_obstacle_ends_verified(two_link_model):
    """Show a blend whose cut hits a ball shrinks until the executed motion is free."""
    path = np.array([[0.0, 0.0], [0.0, 1.5], [1.5, 1.5]])
    full = BlendedPath(path, np.array([0.0, 0.75, 0.0]))  # half of each segment
    _, begin, end = full.blend_intervals[0]
    cut = full(0.5 * (begin + end))
    # A 5 cm ball at the tip of the arm in the middle of the wide blend, clear of the path.
    ball = Obstacle('ball', 'sphere',
                    pose_matrix(two_link_model.point_position(cut, 'tool_link', [0, 0, 0])),
                    radius=0.05)
    world = CollisionWorld(RobotGeometry(two_link_model), [ball])
    assert world.in_collision(cut)
    assert world.first_collision(_dense_polyline(path)) == -1
    answers = []

    def first_collision(Q):
        answers.append(world.first_collision(Q))
        return answers[-1]

    limits = JointLimits.from_parameters(two_link_model.velocity_limits, 1.0, 2.0, 30.0)
    result = smooth_trajectory(path, limits, first_collision, max_deviation=0.3)
    assert answers[0] >= 0 and answers[-1] == -1 and result.attempts == len(answers) > 1
    q, v, _, _ = _executed(result)
    assert world.first_collision(q[::2]) == -1
    assert 0.0 < result.blend_radii[1] < 0.75 and count_stops(v) == 0


def test_polyline_fallback_when_no_blend_verifies(two_link_model):
    """Show that a check refusing any motion off the segments gives rests at the corners."""
    path = np.array([[0.0, 0.0], [0.8, 0.2], [0.3, 1.0], [1.0, 1.2]])
    a, d = path[:-1], np.diff(path, axis=0)

    def on_segments(Q):
        w = np.clip(np.einsum('skn,kn->sk', Q[:, None] - a, d) / (d * d).sum(axis=1), 0, 1)
        gaps = np.linalg.norm(Q[:, None] - (a + w[..., None] * d), axis=2).min(axis=1)
        off = np.flatnonzero(gaps > 1e-6)
        return int(off[0]) if len(off) else -1

    limits = JointLimits.from_parameters(two_link_model.velocity_limits, 1.0, 2.0, 30.0)
    result = smooth_trajectory(path, limits, on_segments)
    assert result.rests == (1, 2)
    _, v, _, _ = _executed(result)
    assert count_stops(v) == 2 and result.max_deviation <= 1e-6


def test_verification_that_always_fails_raises(two_link_model):
    """Show that nothing is returned when even the polyline fails a check of every sample."""
    limits = JointLimits.from_parameters(two_link_model.velocity_limits, 1.0, 2.0, 30.0)
    with pytest.raises(TrajectoryVerificationError):
        smooth_trajectory(np.array([[0.0, 0.0], [0.5, 0.5], [1.0, 0.0]]), limits,
                          lambda Q: len(Q) - 1, on_path_tolerance=-1.0)
