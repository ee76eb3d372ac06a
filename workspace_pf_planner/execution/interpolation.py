# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Sample a point trajectory exactly as a Jazzy joint_trajectory_controller interpolates it.

The controller picks the polynomial from the fields every point carries: linear with
positions only, a cubic with velocities, a quintic with accelerations too. Before the first
point it moves from the state it had when it first sampled the trajectory; after the last point
it holds that point. The planner verifies this motion, and the emulator executes it, so both
call this one module.
"""

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np


@dataclass(frozen=True)
class KinematicState:
    """Joint positions, velocities and accelerations at one instant."""

    positions: np.ndarray  # (n,) [rad or m]
    velocities: np.ndarray  # (n,) [/s]
    accelerations: np.ndarray  # (n,) [/s^2]

    @classmethod
    def at_rest(cls, positions) -> 'KinematicState':
        """Return the state of an arm standing still at ``positions``."""
        q = np.asarray(positions, dtype=float)
        return cls(q.copy(), np.zeros_like(q), np.zeros_like(q))


@dataclass(frozen=True)
class PointTrajectory:
    """The points of one JointTrajectory message, as arrays."""

    times: np.ndarray  # (M,) time_from_start [s], strictly increasing, >= 0
    positions: np.ndarray  # (M, n)
    velocities: Optional[np.ndarray] = None  # (M, n) or None when the message has none
    accelerations: Optional[np.ndarray] = None  # (M, n), only with velocities

    @property
    def degree(self) -> int:
        """Return the polynomial degree the controller uses between points: 1, 3 or 5."""
        if self.velocities is None:
            return 1
        return 3 if self.accelerations is None else 5

    @property
    def duration(self) -> float:
        """Return the time of the last point [s]."""
        return float(self.times[-1])

    def sample(self, t: float, start: KinematicState) -> KinematicState:
        """Return the commanded state ``t`` seconds after the trajectory took effect.

        Args:
            t: time since the controller first sampled the trajectory [s].
            start: the controller's state at that first sample.
        """
        q, v, a = self.sample_many(np.array([t], dtype=float), start)
        return KinematicState(q[0], v[0], a[0])

    def sample_many(self, ts: np.ndarray, start: KinematicState
                    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return positions, velocities and accelerations (K, n) at the times ``ts`` (K,)."""
        n = self.positions.shape[1]
        m = len(self.times)
        zeros = np.zeros_like(self.positions)
        vel = self.velocities if self.velocities is not None else zeros
        acc = self.accelerations if self.accelerations is not None else zeros
        # Knot 0 is the start state at time 0; knots 1..M are the message's points.
        knots = Knots(times=np.concatenate(([0.0], self.times)),
                      positions=np.vstack((start.positions.reshape(1, n), self.positions)),
                      velocities=np.vstack((start.velocities.reshape(1, n), vel)),
                      accelerations=np.vstack((start.accelerations.reshape(1, n), acc)),
                      has_velocities=np.full(m + 1, self.velocities is not None),
                      has_accelerations=np.full(m + 1, self.accelerations is not None))
        return sample_knots(knots, ts)


@dataclass(frozen=True)
class Knots:
    """The controller's state before a trajectory (knot 0) and the trajectory's points.

    Each point may or may not carry velocities and accelerations (the controller accepts a
    message whose points differ in that); a missing field is stored as zeros and flagged.
    """

    times: np.ndarray  # (M + 1,) absolute [s]; times[1:] strictly increasing
    positions: np.ndarray  # (M + 1, n)
    velocities: np.ndarray  # (M + 1, n), zeros where not given
    accelerations: np.ndarray  # (M + 1, n), zeros where not given
    has_velocities: np.ndarray  # (M + 1,) bool
    has_accelerations: np.ndarray  # (M + 1,) bool


def sample_knots(knots: Knots, ts: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return positions, velocities, accelerations (K, n) at the times ``ts`` (K,).

    This is the controller's ``Trajectory::sample``: before the first point, the segment
    from knot 0 (the state at first sample, at its time) to the first point; between points
    the polynomial both ends' fields allow (linear, cubic with velocities at both ends, quintic
    with accelerations too); at and after the last point, that point. A point whose time is not
    after knot 0 (a stamp in the past) is never the end of a first segment: sampling starts
    inside the message's own segments. A segment where both ends carry accelerations but not
    both velocities has no polynomial in the controller, which then commands zeros.

    Args:
        knots: knot 0 and the points, in absolute time.
        ts: sample times, none before ``knots.times[0]`` [s].
    """
    ts = np.atleast_1d(np.asarray(ts, dtype=float))
    point_times = knots.times[1:]
    m = len(point_times)
    # Knot index of each sample's segment start: 0 before the first point, m when held.
    a = np.searchsorted(point_times, ts, side='right')
    held = a >= m
    a = np.minimum(a, m - 1)
    b = a + 1
    t_a, t_b = knots.times[a], knots.times[b]
    duration = (t_b - t_a)[:, None]
    elapsed = (ts - t_a)[:, None]
    # Outside [0, duration] the controller clamps the time and falls back to linear.
    clamped = (elapsed < 0.0) | (elapsed > duration)
    elapsed = np.clip(elapsed, 0.0, np.maximum(duration, 0.0))
    safe = np.where(duration > 0.0, duration, 1.0)
    has_v = knots.has_velocities[a] & knots.has_velocities[b] & ~clamped[:, 0]
    has_a = knots.has_accelerations[a] & knots.has_accelerations[b] & ~clamped[:, 0]
    p0, v0, a0 = knots.positions[a], knots.velocities[a], knots.accelerations[a]
    p1, v1, a1 = knots.positions[b], knots.velocities[b], knots.accelerations[b]
    q = np.zeros_like(p0)
    v = np.zeros_like(p0)
    acc = np.zeros_like(p0)
    for degree, rows in ((1, ~has_v & ~has_a), (3, has_v & ~has_a), (5, has_v & has_a)):
        if not rows.any():
            continue
        q[rows], v[rows], acc[rows] = segment_state(
            p0[rows], v0[rows], a0[rows], p1[rows], v1[rows], a1[rows], safe[rows],
            elapsed[rows], degree)
    q[held] = knots.positions[m]
    v[held] = knots.velocities[m]
    acc[held] = knots.accelerations[m]
    return q, v, acc


def segment_state(p0, v0, a0, p1, v1, a1, T, t, degree: int
                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return position, velocity, acceleration at ``t`` in [0, T] on one segment.

    The coefficients are those of the controller's ``interpolate_between_points``; every
    argument broadcasts (one row per sample, one column per joint).
    """
    if degree == 1:
        slope = (p1 - p0) / T
        return p0 + slope * t, slope + 0.0 * t, np.zeros_like(p0 + 0.0 * t)
    if degree == 3:
        c0, c1 = p0, v0
        c2 = (-3.0 * p0 + 3.0 * p1 - 2.0 * v0 * T - v1 * T) / T ** 2
        c3 = (2.0 * p0 - 2.0 * p1 + v0 * T + v1 * T) / T ** 3
        q = c0 + t * (c1 + t * (c2 + t * c3))
        v = c1 + t * (2.0 * c2 + t * 3.0 * c3)
        a = 2.0 * c2 + 6.0 * c3 * t
        return q, v, a
    c0, c1, c2, c3, c4, c5 = quintic_coefficients(p0, v0, a0, p1, v1, a1, T)
    q = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
    v = c1 + t * (2.0 * c2 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5)))
    a = 2.0 * c2 + t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5))
    return q, v, a


def quintic_coefficients(p0, v0, a0, p1, v1, a1, T) -> Tuple[np.ndarray, ...]:
    """Return c0..c5 of the quintic with both ends' positions, velocities, accelerations.

    The controller's ``interpolate_between_points`` polynomial over [0, T]; every argument
    broadcasts.
    """
    T2, T3 = T ** 2, T ** 3
    c3 = (-20.0 * p0 + 20.0 * p1 - 3.0 * a0 * T2 + a1 * T2
          - 12.0 * v0 * T - 8.0 * v1 * T) / (2.0 * T3)
    c4 = (30.0 * p0 - 30.0 * p1 + 3.0 * a0 * T2 - 2.0 * a1 * T2
          + 16.0 * v0 * T + 14.0 * v1 * T) / (2.0 * T3 * T)
    c5 = (-12.0 * p0 + 12.0 * p1 - a0 * T2 + a1 * T2
          - 6.0 * v0 * T - 6.0 * v1 * T) / (2.0 * T3 * T2)
    return p0, v0, 0.5 * a0, c3, c4, c5
