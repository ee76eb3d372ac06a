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
        ts = np.asarray(ts, dtype=float)
        n = self.positions.shape[1]
        zeros = np.zeros_like(self.positions)
        vel = self.velocities if self.velocities is not None else zeros
        acc = self.accelerations if self.accelerations is not None else zeros
        # Knot 0 is the start state at time 0; knots 1..M are the message's points.
        knot_t = np.concatenate(([0.0], self.times))
        knot_q = np.vstack((start.positions.reshape(1, n), self.positions))
        knot_v = np.vstack((start.velocities.reshape(1, n), vel))
        knot_a = np.vstack((start.accelerations.reshape(1, n), acc))
        segment = np.clip(np.searchsorted(knot_t, ts, side='right') - 1, 0, len(knot_t) - 2)
        t_a, t_b = knot_t[segment], knot_t[segment + 1]
        duration = t_b - t_a
        held = (ts >= self.times[-1]) | (duration <= 0.0)
        duration = np.where(duration > 0.0, duration, 1.0)[:, None]
        tau = np.clip(ts - t_a, 0.0, None)[:, None]
        q, v, a = segment_state(knot_q[segment], knot_v[segment], knot_a[segment],
                                knot_q[segment + 1], knot_v[segment + 1], knot_a[segment + 1],
                                duration, tau, self.degree)
        last = len(knot_t) - 1
        q[held], v[held], a[held] = knot_q[last], knot_v[last], knot_a[last]
        return q, v, a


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
    c0, c1, c2 = p0, v0, 0.5 * a0
    T2, T3 = T ** 2, T ** 3
    c3 = (-20.0 * p0 + 20.0 * p1 - 3.0 * a0 * T2 + a1 * T2
          - 12.0 * v0 * T - 8.0 * v1 * T) / (2.0 * T3)
    c4 = (30.0 * p0 - 30.0 * p1 + 3.0 * a0 * T2 - 2.0 * a1 * T2
          + 16.0 * v0 * T + 14.0 * v1 * T) / (2.0 * T3 * T)
    c5 = (-12.0 * p0 + 12.0 * p1 - a0 * T2 + a1 * T2
          - 6.0 * v0 * T - 6.0 * v1 * T) / (2.0 * T3 * T2)
    q = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
    v = c1 + t * (2.0 * c2 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5)))
    a = 2.0 * c2 + t * (6.0 * c3 + t * (12.0 * c4 + t * 20.0 * c5))
    return q, v, a
