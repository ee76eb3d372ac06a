# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""From a verified polyline path to a smooth, limit-respecting, verified point trajectory.

Geometry: every interior corner is rounded by a quintic blend that leaves the two straight
segments at a distance ``r`` before and after the corner, with matching tangent and zero
curvature, so the path is C2 and straight (on the verified segments) away from the corners.

Timing: TOPP-RA (toppra's method, compiled: ``kernels.time_optimal_squared_speeds``) gives
the time-optimal path velocity within the joint velocity and acceleration limits (a
piecewise-constant path acceleration). It has no jerk limit and ruckig cannot follow a
given path, so the path position is averaged over a sliding window
of width ``tau`` (``jerk_window``, a few a_max / j_max): the path acceleration becomes
continuous and its rate is bounded by the largest step of acceleration over ``tau``, at a
cost of ``tau`` in duration (once per rest-to-rest piece, not per corner). A narrow window
costs less but leaves more to the local stretch; each piece keeps the fastest of a few
windows after its stretch. The joint states
at points ``point_spacing`` apart are then measured on the quintic splines the controller
interpolates between them, and time is stretched locally where a limit is still exceeded
(positions stay on the path).

Verification: the published splines are sampled densely; the samples off the verified
segments (the blends and their surroundings) are given to the caller's check;
where a blend fails, its radius shrinks, and after a few shrinks the arm rests at that
waypoint (the path is split there, rest to rest). The worst case is the whole polyline, rest
to rest, which is the verified path itself.
"""

from dataclasses import dataclass
import math
from typing import Callable, List, Optional, Tuple

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.interpolator import AbstractGeometricPath

from .. import kernels
from ..exceptions import PlannerError
from .interpolation import (
    KinematicState, PointTrajectory, quintic_coefficients, segment_state)
from .limits import JointLimits

# The timing works at these fractions of the velocity and acceleration limits: between grid
# points and after the jerk window the motion may exceed them slightly, and the local
# stretch then has little to do. Both below _ACCEPT (the acceleration's square root), so
# that the cruise and the acceleration at those limits are not stretched.
_TIMING_MARGIN = 0.997
_TIMING_ACCELERATION_MARGIN = 0.988
# Stretch to this fraction of the limit, and accept up to _ACCEPT: the peaks of a segment
# may fall between its measured instants. A stretch to far below the limit costs time.
_STRETCH_TARGET = 0.997
_ACCEPT = 0.999
# Sub-samples per published segment where the limits are measured.
_MEASURE_SAMPLES = 24
# A blend that fails verification shrinks by this factor; after this many shrinks, the arm
# rests at its waypoint instead. A small blend stays close to its verified corner, so it
# shrinks far (to a few thousandths of its radius) before the arm has to stop there; in small
# steps, so that a blend that failed by a little stays nearly as wide.
_SHRINK = 0.7
_MAX_SHRINKS = 18
# The averaging window is this many times a_max / j_max: twice bounds the jerk of a step
# from +a_max to -a_max (enough on a straight piece); more, through blends, also softens the
# jerk of the path's changing curvature, which the local stretch otherwise pays for.
_JERK_WINDOW = 2.0
_JERK_WINDOW_BLENDED = 3.0
# ...and at least this many point spacings: the quintic through points on either side of a
# step in acceleration overshoots it.
_WINDOW_POINTS = 1.0
# The tapered window widens and narrows over this time [s]: slowly enough that its change
# adds little acceleration and jerk (sdd * w * dw/dt and the like).
_TAPER_TIME = 0.4
# Share of the jerk limit the path velocity cap at the blends leaves to the curvature term
# (the rest is for the path acceleration's own terms and the window).
_CURVATURE_JERK = 0.5
# Share of the first and the last segment their one blend may take.
_END_SHARE = 0.95


class TrajectoryVerificationError(PlannerError):
    """Even the rest-to-rest polyline failed the caller's verification."""


@dataclass(frozen=True)
class SmoothTrajectory:
    """A verified trajectory and how it was obtained."""

    trajectory: PointTrajectory  # the points to publish (the first one after time 0)
    start: KinematicState  # at rest at path[0]
    rests: Tuple[int, ...]  # interior waypoints (indices into path) where the arm stops
    blend_radii: np.ndarray  # (K,) joint-space blend distance at each waypoint [rad]
    max_deviation: float  # largest joint-space distance of the motion from the path [rad]
    sample_times: np.ndarray  # (S,) times of the verified dense samples [s]
    # (S, n) the executed motion, at most max_step apart: those off the path passed the
    # caller's check, the others lie on its verified segments.
    samples: np.ndarray
    attempts: int  # verifications run

    @property
    def duration(self) -> float:
        """Return the duration of the motion [s]."""
        return self.trajectory.duration


class BlendedPath(AbstractGeometricPath):
    """A polyline with quintic blends at its corners (a toppra geometric path, for the reference).

    The path parameter is the joint-space arc length along the straight parts; a blend
    of radius ``r`` takes ``2 r`` of it.
    """

    def __init__(self, waypoints: np.ndarray, radii: np.ndarray):
        """Build the pieces; ``radii`` (K,) are zero at both ends, positive inside."""
        waypoints = np.asarray(waypoints, float)
        directions = np.diff(waypoints, axis=0)
        lengths = np.linalg.norm(directions, axis=1)
        units = directions / lengths[:, None]
        starts, kinds, p0, v0, p1, v1, spans = [], [], [], [], [], [], []
        s = 0.0
        self.blend_intervals = []  # (waypoint index, s where it starts, s where it ends)

        def add(kind, a, u_a, b, u_b, span):
            nonlocal s
            if span <= 0.0:
                return
            starts.append(s)
            kinds.append(kind)
            p0.append(a)
            v0.append(u_a)
            p1.append(b)
            v1.append(u_b)
            spans.append(span)
            s += span

        for i in range(len(lengths)):
            begin = waypoints[i] + radii[i] * units[i]
            end = waypoints[i + 1] - radii[i + 1] * units[i]
            add(0, begin, units[i], end, units[i], lengths[i] - radii[i] - radii[i + 1])
            if i + 1 < len(lengths) and radii[i + 1] > 0.0:
                r = radii[i + 1]
                self.blend_intervals.append((i + 1, s, s + 2.0 * r))
                add(1, end, units[i], waypoints[i + 1] + r * units[i + 1], units[i + 1],
                    2.0 * r)
        self._starts = np.array(starts)
        self._kinds = np.array(kinds)
        self._p0, self._v0 = np.array(p0), np.array(v0)
        self._p1, self._v1 = np.array(p1), np.array(v1)
        self._spans = np.array(spans)
        self.length = s
        self.end = waypoints[-1].copy()  # exactly: a goal at a joint limit stays at it
        self._dof = waypoints.shape[1]

    @property
    def dof(self) -> int:
        """Return the number of joints."""
        return self._dof

    @property
    def path_interval(self) -> np.ndarray:
        """Return the first and last path parameter."""
        return np.array([0.0, self.length])

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        """Return positions (order 0) or their first or second derivative along the path."""
        ss = np.atleast_1d(np.asarray(path_positions, float))
        piece = np.clip(np.searchsorted(self._starts, ss, side='right') - 1, 0,
                        len(self._starts) - 1)
        u = np.clip(ss - self._starts[piece], 0.0, self._spans[piece])[:, None]
        p0, v0 = self._p0[piece], self._v0[piece]
        q, dq, ddq = segment_state(p0, v0, np.zeros_like(p0), self._p1[piece],
                                   self._v1[piece], np.zeros_like(p0),
                                   self._spans[piece][:, None], u, 5)
        line = self._kinds[piece] == 0
        q[line] = p0[line] + v0[line] * u[line]
        dq[line] = v0[line]
        ddq[line] = 0.0
        out = (q, dq, ddq)[order]
        return out[0] if np.ndim(path_positions) == 0 else out


class _TimeLaw:
    """Path position s(t) with piecewise-constant acceleration, at rest before and after."""

    def __init__(self, gridpoints: np.ndarray, sd: np.ndarray):
        ds = np.diff(gridpoints)
        mean = 0.5 * (sd[:-1] + sd[1:])
        dt = ds / np.maximum(mean, 1e-12)
        self.t = np.concatenate(([0.0], np.cumsum(dt)))
        self.s, self.sd = gridpoints, sd
        self.sdd = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds)
        # Integral of s from 0 to each grid time, for the sliding window.
        self.S = np.concatenate(([0.0], np.cumsum(
            gridpoints[:-1] * dt + sd[:-1] * dt ** 2 / 2.0 + self.sdd * dt ** 3 / 6.0)))
        self.duration = float(self.t[-1])
        self.length = float(gridpoints[-1])

    def evaluate(self, t: np.ndarray):
        """Return s, its integral, s-dot and s-ddot at times ``t`` (any real times)."""
        t = np.asarray(t, float)
        i = np.clip(np.searchsorted(self.t, t, side='right') - 1, 0, len(self.sdd) - 1)
        tau = np.clip(t - self.t[i], 0.0, self.t[i + 1] - self.t[i])
        s0, v0, a = self.s[i], self.sd[i], self.sdd[i]
        s = s0 + v0 * tau + 0.5 * a * tau ** 2
        S = self.S[i] + s0 * tau + v0 * tau ** 2 / 2.0 + a * tau ** 3 / 6.0
        sd = v0 + a * tau
        sdd = np.where((t >= 0.0) & (t <= self.duration), a, 0.0)
        before, after = t < 0.0, t > self.duration
        s = np.where(before, 0.0, np.where(after, self.length, s))
        sd = np.where(before | after, 0.0, sd)
        S_after = self.S[-1] + self.length * (t - self.duration)
        S = np.where(before, 0.0, np.where(after, S_after, S))
        return s, S, sd, sdd

    def windowed(self, t: np.ndarray, width: float):
        """Return s, s-dot, s-ddot of the law averaged over [t - width/2, t + width/2]."""
        if width <= 0.0:
            s, _, sd, sdd = self.evaluate(t)
            return s, sd, sdd
        s_hi, S_hi, sd_hi, _ = self.evaluate(t + 0.5 * width)
        s_lo, S_lo, sd_lo, _ = self.evaluate(t - 0.5 * width)
        return (S_hi - S_lo) / width, (s_hi - s_lo) / width, (sd_hi - sd_lo) / width

    def tapered(self, t: np.ndarray, width: np.ndarray, rate: np.ndarray, curve: np.ndarray):
        """Return s, s-dot, s-ddot of the law averaged over a window that changes in time.

        The window at ``t`` is [t - w/2, t + w/2] with w = ``width`` (positive), its first
        and second time derivatives ``rate`` and ``curve``; the derivatives returned are
        exact for it.
        """
        half, half_rate, half_curve = 0.5 * width, 0.5 * rate, 0.5 * curve
        s_hi, S_hi, sd_hi, _ = self.evaluate(t + half)
        s_lo, S_lo, sd_lo, _ = self.evaluate(t - half)
        n = S_hi - S_lo
        n1 = s_hi * (1.0 + half_rate) - s_lo * (1.0 - half_rate)
        n2 = (sd_hi * (1.0 + half_rate) ** 2 - sd_lo * (1.0 - half_rate) ** 2
              + (s_hi + s_lo) * half_curve)
        s = n / width
        sd = n1 / width - n * rate / width ** 2
        sdd = (n2 / width - 2.0 * n1 * rate / width ** 2 - n * curve / width ** 2
               + 2.0 * n * rate ** 2 / width ** 3)
        return s, sd, sdd


def polyline_projection(Q: np.ndarray, polyline: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Return each configuration's joint-space distance to a polyline (K, n) and its segment.

    Both (S,): the distance to the nearest segment, and that segment's index (the first of
    equally near ones).
    """
    a, b = polyline[:-1], polyline[1:]
    d = b - a
    dd = np.maximum(np.einsum('kn,kn->k', d, d), 1e-300)
    best = np.full(len(Q), np.inf)
    segment = np.zeros(len(Q), dtype=int)
    for start in range(0, len(Q), 512):
        chunk = Q[start:start + 512, None, :]
        w = np.clip(np.einsum('skn,kn->sk', chunk - a, d) / dd, 0.0, 1.0)
        gap = np.linalg.norm(chunk - (a + w[..., None] * d), axis=2)
        segment[start:start + 512] = gap.argmin(axis=1)
        best[start:start + 512] = gap.min(axis=1)
    return best, segment


def _unit_blend_deviation(u_in: np.ndarray, u_out: np.ndarray) -> float:
    """Return the distance from the polyline of a blend of radius 1 between two unit legs."""
    corner = np.zeros_like(u_in)
    legs = np.array([-u_in, corner, u_out])
    path = BlendedPath(legs, np.array([0.0, 1.0, 0.0]))
    ss = np.linspace(0.0, path.length, 41)
    return float(polyline_projection(path(ss), legs)[0].max())


def _blend_radii(path: np.ndarray, max_deviation: float) -> np.ndarray:
    """Return the largest blend radius at each corner that keeps within ``max_deviation``."""
    radii = np.zeros(len(path))
    directions = np.diff(path, axis=0)
    lengths = np.linalg.norm(directions, axis=1)
    # A segment between two blends gives each half of its length; the first and the last
    # segment have one blend only, which may take all but a sliver of it.
    share = np.full(len(lengths), 0.5)
    share[[0, -1]] = _END_SHARE
    for i in range(1, len(path) - 1):
        u_in, u_out = directions[i - 1] / lengths[i - 1], directions[i] / lengths[i]
        deviation = _unit_blend_deviation(u_in, u_out)
        bound = min(share[i - 1] * lengths[i - 1], share[i] * lengths[i])
        radii[i] = bound if deviation <= 1e-12 else min(bound, max_deviation / deviation)
    return radii


def _gridpoints(path: BlendedPath, grid_step: float) -> np.ndarray:
    """Return the timing grid: uniform along the path, and dense across every blend."""
    count = int(min(1000, max(50, math.ceil(path.length / grid_step))))
    grid = [np.linspace(0.0, path.length, count + 1)]
    for _, begin, end in path.blend_intervals:
        grid.append(np.linspace(begin, end, 9))
    grid = np.unique(np.clip(np.concatenate(grid), 0.0, path.length))
    keep = np.concatenate(([True], np.diff(grid) > 1e-9 * max(path.length, 1.0)))
    grid = grid[keep]
    grid[-1] = path.length
    return grid


def _jerk_aware_velocity(path: BlendedPath, limits: JointLimits, grid: np.ndarray,
                         velocity: np.ndarray) -> np.ndarray:
    """Return joint velocity bounds (G, n) that also cap the path speed through the blends.

    The dominant jerk term there, the third path derivative times s-dot cubed, stays within
    ``_CURVATURE_JERK`` of the jerk limit: the timing then slows down before the blend
    within the acceleration limits, instead of the stretch doing it afterwards.
    """
    bound = np.broadcast_to(velocity, (len(grid), len(velocity)))
    if not path.blend_intervals:
        return bound
    third = np.abs(np.gradient(path(grid, 2), grid, axis=0))
    if not np.any(third > 1e-9):
        return bound
    with np.errstate(divide='ignore'):
        cap = np.min(np.cbrt(_CURVATURE_JERK * limits.jerk / third), axis=1)
    cap = np.minimum(cap, 1e9)  # finite where the path is straight: 0 x inf is no bound
    return np.minimum(velocity, np.maximum(np.abs(path(grid, 1)) * cap[:, None], 1e-9))


def _time_optimal(path: BlendedPath, limits: JointLimits, grid: np.ndarray,
                  margin: float = _TIMING_MARGIN,
                  acceleration_margin: float = _TIMING_ACCELERATION_MARGIN) -> _TimeLaw:
    """Return the time-optimal rest-to-rest law along ``path`` on ``grid`` (TOPP-RA).

    Within ``margin`` of the velocity limits (jerk-aware through the blends,
    ``_jerk_aware_velocity``) and ``acceleration_margin`` of the acceleration limits, by the
    compiled ``kernels.time_optimal_squared_speeds``.
    """
    first, second = path(grid, 1), path(grid, 2)
    bound = _jerk_aware_velocity(path, limits, grid, margin * limits.velocity)
    with np.errstate(divide='ignore'):
        speed = np.min(bound / np.abs(first), axis=1)
    constraints = kernels.PathConstraints(
        np.ascontiguousarray(first), np.ascontiguousarray(second), np.diff(grid),
        acceleration_margin * limits.acceleration, np.minimum(speed, 1e9) ** 2)
    x = kernels.time_optimal_squared_speeds(constraints)
    if len(x) == 0:
        raise PlannerError('the path could not be timed (badly conditioned geometry)')
    return _TimeLaw(grid, np.sqrt(np.maximum(x, 0.0)))


def _toppra_law(path: BlendedPath, limits: JointLimits, grid: np.ndarray) -> _TimeLaw:
    """Return toppra's time-optimal law at the full limits (the independent reference)."""
    constraints = [
        toppra.constraint.JointAccelerationConstraint(
            np.column_stack((-limits.acceleration, limits.acceleration))),
        toppra.constraint.JointVelocityConstraint(
            np.column_stack((-limits.velocity, limits.velocity)))]
    instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=grid,
                                       solver_wrapper='seidel')
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    if sd is None:
        raise PlannerError('toppra could not time the path (badly conditioned geometry)')
    sd = np.sqrt(np.maximum(np.asarray(sd, float) ** 2, 0.0))
    sd[0] = sd[-1] = 0.0
    return _TimeLaw(grid, sd)


def jerk_window(limits: JointLimits, spacing: float = 0.0, blended: bool = True) -> float:
    """Return the averaging window [s] that bounds the jerk of a bang-bang acceleration.

    At least ``_WINDOW_POINTS`` point spacings: the quintic through points on either side
    of a step in acceleration overshoots it. ``blended``: the piece has blends.
    """
    factor = _JERK_WINDOW_BLENDED if blended else _JERK_WINDOW
    return float(max(np.max(factor * limits.acceleration / limits.jerk),
                     _WINDOW_POINTS * spacing))


def _smoothstep(x: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the quintic step from 0 to 1 on [0, 1] and its first two derivatives."""
    x = np.clip(x, 0.0, 1.0)
    return (x ** 3 * (10.0 + x * (-15.0 + 6.0 * x)), 30.0 * x ** 2 * (1.0 - x) ** 2,
            60.0 * x * (1.0 - x) * (1.0 - 2.0 * x))


def _taper(t: np.ndarray, duration: float, wide: float, narrow: float):
    """Return the window (and its two time derivatives) that is ``narrow`` at both ends.

    Only the window at the ends costs duration (half of it each): inside, averaging moves
    no time. The window widens to ``wide`` over ``_TAPER_TIME`` after the start and narrows
    back as long before the end.
    """
    up, up_rate, up_curve = _smoothstep((t - narrow) / _TAPER_TIME)
    down, down_rate, down_curve = _smoothstep(
        (t - (duration - narrow - _TAPER_TIME)) / _TAPER_TIME)
    span = wide - narrow
    return (narrow + span * (up - down), span * (up_rate - down_rate) / _TAPER_TIME,
            span * (up_curve - down_curve) / _TAPER_TIME ** 2)


def _piece_points(path: BlendedPath, law: _TimeLaw, window: float, spacing: float,
                  end_window: Optional[float] = None):
    """Return times, s, positions, velocities, accelerations of one piece, rest to rest.

    ``end_window``: narrower window at both ends (``_taper``), else ``window`` throughout.
    """
    end = window if end_window is None else end_window
    duration = law.duration + end
    count = max(2, int(math.ceil(duration / spacing)))
    t = np.linspace(0.0, duration, count + 1)
    if end_window is None:
        s, sd, sdd = law.windowed(t - 0.5 * window, window)
    else:
        s, sd, sdd = law.tapered(t - 0.5 * end, *_taper(t, duration, window, end))
    s = np.clip(s, 0.0, path.length)
    q, dq, ddq = path(s, 0), path(s, 1), path(s, 2)
    v = dq * sd[:, None]
    a = ddq * (sd ** 2)[:, None] + dq * sdd[:, None]
    v[[0, -1]] = 0.0
    a[[0, -1]] = 0.0
    q[-1] = path.end
    return t, s, q, v, a


def limit_ratios(trajectory: PointTrajectory, start: KinematicState, limits: JointLimits,
                 samples: int = _MEASURE_SAMPLES) -> np.ndarray:
    """Return, per published segment, how far the controller's spline uses its limits.

    The ratio is the largest of |v| / v_max, sqrt(|a| / a_max) and cbrt(|j| / j_max) over
    the joints and over ``samples`` + 1 instants of the segment, from the quintic's own
    derivatives (the trajectory carries velocities and accelerations at every point, as
    the smooth ones do): stretching a segment's time by that factor brings it within the
    limits.

    Returns:
        (M,) ratios, one per segment from the start state to point 1, then between points.
    """
    knots = np.concatenate(([0.0], trajectory.times))
    T = np.diff(knots)[:, None, None]  # (M, 1, 1)
    q = np.vstack((start.positions[None], trajectory.positions))
    v = np.vstack((start.velocities[None], trajectory.velocities))
    a = np.vstack((start.accelerations[None], trajectory.accelerations))
    _, c1, c2, c3, c4, c5 = (c[:, None, :] for c in quintic_coefficients(
        q[:-1], v[:-1], a[:-1], q[1:], v[1:], a[1:], T[:, :, 0]))
    t = T * np.linspace(0.0, 1.0, samples + 1)[None, :, None]  # (M, S, 1)
    speed = c1 + t * (2.0 * c2 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5)))
    acceleration = 2.0 * c2 + t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5))
    jerk = 6.0 * c3 + t * (24.0 * c4 + t * 60.0 * c5)
    ratio_v = np.max(np.abs(speed) / limits.velocity, axis=(1, 2))
    ratio_a = np.sqrt(np.max(np.abs(acceleration) / limits.acceleration, axis=(1, 2)))
    ratio_j = np.cbrt(np.max(np.abs(jerk) / limits.jerk, axis=(1, 2)))
    return np.maximum(np.maximum(ratio_v, ratio_a), ratio_j)


def _stretch(t, q, v, a, need: np.ndarray, spread: int):
    """Dilate time locally by factors ``need`` (per segment) tapered over ``spread`` points.

    With t -> the new time tau(t) = integral of lambda: v' = v / lambda and
    a' = a / lambda^2 - v lambda' / lambda^3; positions are unchanged.
    """
    excess = np.zeros(len(t))
    over = np.maximum(need - 1.0, 0.0)
    excess[:-1] = np.maximum(excess[:-1], over)
    excess[1:] = np.maximum(excess[1:], over)
    taper = np.zeros(len(t))
    for shift in range(-spread, spread + 1):
        weight = 1.0 - abs(shift) / (spread + 1.0)
        rolled = np.roll(excess, shift)
        if shift > 0:
            rolled[:shift] = 0.0
        elif shift < 0:
            rolled[shift:] = 0.0
        taper = np.maximum(taper, weight * rolled)
    lam = 1.0 + taper
    rate = np.zeros(len(t))
    rate[1:-1] = (lam[2:] - lam[:-2]) / (t[2:] - t[:-2])
    tau = np.concatenate(([0.0], np.cumsum(np.diff(t) * 0.5 * (lam[:-1] + lam[1:]))))
    v2 = v / lam[:, None]
    a2 = a / (lam ** 2)[:, None] - v * (rate / lam ** 3)[:, None]
    return tau, q, v2, a2


def _retime(t, q, v, a, limits: JointLimits, start: KinematicState, spread: int,
            iterations: int = 12):
    """Stretch time where the controller's splines exceed a limit; uniformly at worst."""
    for _ in range(iterations):
        ratios = limit_ratios(PointTrajectory(t[1:], q[1:], v[1:], a[1:]), start, limits)
        if ratios.max() <= _ACCEPT:
            return t, q, v, a
        t, q, v, a = _stretch(t, q, v, a, ratios / _STRETCH_TARGET, spread)
    ratios = limit_ratios(PointTrajectory(t[1:], q[1:], v[1:], a[1:]), start, limits)
    scale = max(1.0, float(ratios.max()) / _STRETCH_TARGET)
    # A uniform dilation is exact for the quintic splines: v / k, a / k^2, jerk / k^3.
    return t * scale, q, v / scale, a / scale ** 2


def dense_samples(trajectory: PointTrajectory, start: KinematicState, max_step: float,
                  speed_bound: float) -> Tuple[np.ndarray, np.ndarray]:
    """Return times (S,) and configurations (S, n) of the controller's motion, max_step apart.

    Consecutive configurations differ by at most ``max_step`` in every joint, given that no
    joint moves faster than ``speed_bound``; the first is the start, the last the end.
    """
    h = min(0.004, 0.5 * max_step / max(speed_bound, 1e-9))
    count = max(2, int(math.ceil(trajectory.duration / h)) + 1)
    ts = np.linspace(0.0, trajectory.duration, count)
    Q, _, _ = trajectory.sample_many(ts, start)
    travel = np.concatenate(([0.0], np.cumsum(np.abs(np.diff(Q, axis=0)).max(axis=1))))
    bucket = np.floor(travel / (0.5 * max_step))
    keep = np.concatenate(([True], bucket[1:] != bucket[:-1]))
    keep[-1] = True
    return ts[keep], Q[keep]


def _failures(Q: np.ndarray, off_path: np.ndarray,
              first_collision: Callable[[np.ndarray], int], verified: dict) -> List[int]:
    """Return the first failing sample of every stretch off the path that fails.

    Each stretch is given with the on-path sample before and after it, so that the caller's
    check sees every step of the motion that leaves the verified segments. ``verified``
    remembers the answers by the stretch's bytes: after a blend shrinks, the stretches that
    came out identical are not checked again.
    """
    failures = []
    edges = np.diff(np.concatenate(([0], off_path.astype(int), [0])))
    for begin, end in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
        low, high = max(begin - 1, 0), min(end + 1, len(Q))
        stretch = np.ascontiguousarray(Q[low:high])
        key = stretch.tobytes()
        if key not in verified:
            verified[key] = int(first_collision(stretch))
        if verified[key] >= 0:
            failures.append(low + verified[key])
    return failures


def _split(path: np.ndarray, radii: np.ndarray) -> List[Tuple[int, int]]:
    """Return the (first, last) waypoint indices of the pieces between rests."""
    cuts = [0] + [i for i in range(1, len(path) - 1) if radii[i] <= 0.0] + [len(path) - 1]
    return list(zip(cuts[:-1], cuts[1:]))


def _fastest_piece(path: BlendedPath, law: _TimeLaw, limits: JointLimits, spacing: float):
    """Return the points of one piece (as ``_piece_points``), stretched within the limits.

    The window tapered to the narrowest one at the ends (a_max / j_max, all the law's first
    and last steps of acceleration need) is tried first; the window of ``jerk_window``
    throughout costs its width and whatever it is stretched by, so it is tried only when
    the tapered one was stretched by more, and the piece keeps the faster.
    """
    widest = jerk_window(limits, spacing, bool(path.blend_intervals))
    narrowest = float(max(np.max(limits.acceleration / limits.jerk), _WINDOW_POINTS * spacing))
    candidates = [None]
    if narrowest < widest and law.duration > 2.0 * (narrowest + _TAPER_TIME):
        candidates.insert(0, narrowest)
    spread = max(2, int(math.ceil(2.0 * jerk_window(limits, spacing) / spacing)))
    best = None
    for end_window in candidates:
        if best is not None and best[0][-1] <= law.duration + widest:
            break
        t, s, q, v, a = _piece_points(path, law, widest, spacing, end_window)
        t, q, v, a = _retime(t, q, v, a, limits, KinematicState.at_rest(q[0]), spread)
        if best is None or t[-1] < best[0][-1]:
            best = (t, s, q, v, a)
    return best


def _build(path, radii, limits, spacing, grid_step, max_step):
    """Time every piece, join them at their rests, stretch where over a limit."""
    times, s_all, qs, vs, as_ = [np.zeros(1)], [np.zeros(1)], [path[:1]], [], []
    vs.append(np.zeros((1, path.shape[1])))
    as_.append(np.zeros((1, path.shape[1])))
    intervals = []
    t0 = s0 = 0.0
    for first, last in _split(path, radii):
        piece_radii = radii[first:last + 1].copy()
        piece_radii[[0, -1]] = 0.0
        geometry = BlendedPath(path[first:last + 1], piece_radii)
        law = _time_optimal(geometry, limits, _gridpoints(geometry, grid_step))
        t, s, q, v, a = _fastest_piece(geometry, law, limits, spacing)
        times.append(t0 + t[1:])
        s_all.append(s0 + s[1:])
        qs.append(q[1:])
        vs.append(v[1:])
        as_.append(a[1:])
        intervals.extend((first + i, s0 + b, s0 + e) for i, b, e in geometry.blend_intervals)
        t0 += t[-1]
        s0 += geometry.length
    t, s = np.concatenate(times), np.concatenate(s_all)
    q, v, a = np.vstack(qs), np.vstack(vs), np.vstack(as_)
    start = KinematicState.at_rest(path[0])
    spread = max(2, int(math.ceil(2.0 * jerk_window(limits, spacing) / spacing)))
    t, q, v, a = _retime(t, q, v, a, limits, start, spread)
    trajectory = PointTrajectory(t[1:], q[1:], v[1:], a[1:])
    ts, Q = dense_samples(trajectory, start, max_step, float(limits.velocity.max()))
    return trajectory, start, t, s, intervals, ts, Q


def smooth_trajectory(path: np.ndarray, limits: JointLimits,
                      first_collision: Callable[[np.ndarray], int],
                      max_step: float = 0.01, max_deviation: float = 0.1,
                      point_spacing: float = 0.05, grid_step: float = 0.02,
                      max_attempts: Optional[int] = None,
                      on_path_tolerance: float = 1e-9) -> SmoothTrajectory:
    """Return a smooth trajectory along a verified polyline, verified as the controller runs it.

    Args:
        path: (K, n) waypoints; every straight segment between consecutive ones is verified.
        limits: per-joint velocity, acceleration and jerk limits.
        first_collision: the caller's check of configurations ``Q`` (S, n) in motion order,
            at most ``max_step`` apart: the index of the first one in collision, or -1 (the
            planner's ``CollisionWorld.first_collision``, with whatever it checks between
            consecutive configurations). It is given each stretch of the motion that
            leaves the path, with the on-path sample before and after.
        max_step: largest joint step between verified samples [rad].
        max_deviation: largest joint-space distance of a blend from its corner's segments
            [rad]; a blend also takes at most half of each segment beside it.
        point_spacing: time between published points [s] (the last piece's may be shorter).
        grid_step: path resolution of the timing grid [rad].
        max_attempts: verifications before giving up on blends (default: enough to shrink
            every corner to a rest; the failing blends shrink together).
        on_path_tolerance: samples closer than this to the path [rad] lie on its verified
            segments and are not checked again; negative checks every sample.

    Returns:
        A SmoothTrajectory; its trajectory starts and ends at rest and passed verification.

    Raises:
        TrajectoryVerificationError: even the polyline, rest to rest, failed verification.
    """
    path = np.asarray(path, float)
    keep = np.concatenate(([True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-9))
    indices = np.flatnonzero(keep)
    path = path[keep]
    if len(path) < 2:
        start = KinematicState.at_rest(path[0])
        point = PointTrajectory(np.array([point_spacing]), path[:1].copy(),
                                np.zeros_like(path[:1]), np.zeros_like(path[:1]))
        return SmoothTrajectory(point, start, (), np.zeros(1), 0.0, np.array([0.0]),
                                path[:1].copy(), 0)
    radii = _blend_radii(path, max_deviation)
    shrinks = np.zeros(len(path), int)
    if max_attempts is None:
        max_attempts = 2 * _MAX_SHRINKS + 3
    attempts = 0
    verified = {}
    while True:
        if attempts >= max_attempts - 1:
            radii[:] = 0.0  # the last attempt is the polyline, rest to rest
        trajectory, start, t, s, intervals, ts, Q = _build(
            path, radii, limits, point_spacing, grid_step, max_step)
        attempts += 1
        distance, _ = polyline_projection(Q, path)
        failures = _failures(Q, distance > on_path_tolerance, first_collision, verified)
        if not failures:
            break
        if not intervals:
            raise TrajectoryVerificationError(
                f'the rest-to-rest polyline failed verification at t = {ts[failures[0]]:.3f} s')
        # Every failing stretch shrinks the blends its failing sample's segment runs through.
        culprits = set()
        for bad in failures:
            k = int(np.clip(np.searchsorted(t, ts[bad], side='right') - 1, 0, len(t) - 2))
            low, high = min(s[k], s[k + 1]), max(s[k], s[k + 1])
            near = [i for i, b, e in intervals if b <= high + 1e-9 and e >= low - 1e-9]
            culprits.update(near or [min(intervals, key=lambda iv: min(
                abs(iv[1] - low), abs(iv[2] - high)))[0]])
        for i in culprits:
            shrinks[i] += 1
            radii[i] = 0.0 if shrinks[i] > _MAX_SHRINKS else radii[i] * _SHRINK
    deviation = float(distance.max())
    rests = tuple(int(indices[i]) for i in range(1, len(path) - 1) if radii[i] <= 0.0)
    full_radii = np.zeros(len(keep))
    full_radii[indices] = radii
    return SmoothTrajectory(trajectory, start, rests, full_radii, deviation, ts, Q, attempts)


def count_stops(velocities: np.ndarray, tolerance: float = 1e-3) -> int:
    """Return how often a motion (S, n) comes to rest between its first and last motion."""
    moving = np.abs(velocities).max(axis=1) > tolerance
    if not moving.any():
        return 0
    inside = moving[np.argmax(moving):len(moving) - np.argmax(moving[::-1])]
    return int(np.count_nonzero(inside[1:] & ~inside[:-1]))


def time_optimal_duration(path: np.ndarray, radii: np.ndarray, limits: JointLimits,
                          grid_step: float = 0.01) -> float:
    """Return toppra's time-optimal duration [s] of the blended path, with no jerk limit.

    The reference for ``smooth_trajectory``: the same geometry (the same ``radii``, resting
    where a radius is zero), at the full velocity and acceleration limits.
    """
    path = np.asarray(path, float)
    keep = np.concatenate(([True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-9))
    path, radii = path[keep], np.asarray(radii, float)[keep]
    total = 0.0
    for first, last in _split(path, radii):
        piece_radii = radii[first:last + 1].copy()
        piece_radii[[0, -1]] = 0.0
        geometry = BlendedPath(path[first:last + 1], piece_radii)
        total += _toppra_law(geometry, limits, _gridpoints(geometry, grid_step)).duration
    return total
