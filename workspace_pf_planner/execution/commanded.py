# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""What the controller executes: the last accepted trajectory from the moment it took effect.

The node keeps one of these per published message. It answers where the command is at any
time (to stop or replan from there without a jump) and which configurations are still to be
driven through (to re-check them against new obstacles), both on the controller's spline.
"""

from dataclasses import dataclass
import math

import numpy as np

from .interpolation import KinematicState, PointTrajectory

# Upper bound of the samples of one remainder: a 10 s motion at 1 ms spacing.
_MAX_SAMPLES = 10_000


@dataclass(frozen=True)
class CommandedMotion:
    """A point trajectory as the controller runs it from ``took_effect``."""

    trajectory: PointTrajectory
    start: KinematicState  # the controller's state when it took the trajectory
    took_effect: float  # time.monotonic() of that moment [s]

    @property
    def end_time(self) -> float:
        """Return when the last point is reached (time.monotonic() [s])."""
        return self.took_effect + self.trajectory.duration

    def state_at(self, now: float) -> KinematicState:
        """Return the commanded state at ``now`` (time.monotonic() [s]); held after the end."""
        return self.trajectory.sample(max(0.0, now - self.took_effect), self.start)

    def moving_at(self, now: float, tolerance: float = 1e-6) -> bool:
        """Return whether the command still moves at ``now`` (any joint faster than tolerance)."""
        if now >= self.end_time:
            return False
        return bool(np.max(np.abs(self.state_at(now).velocities)) > tolerance)

    def samples_from(self, now: float, max_step: float) -> np.ndarray:
        """Return configurations (K, n) from ``now`` to the end, on the controller's spline.

        Consecutive rows differ by at most about ``max_step`` in every joint [rad or m], so
        straight checks between them follow the spline to second order in the step.
        """
        elapsed = max(0.0, now - self.took_effect)
        duration = self.trajectory.duration
        if elapsed >= duration:
            return self.state_at(now).positions[None].copy()
        knot_times = self.trajectory.times[self.trajectory.times > elapsed]
        count = 64
        while True:  # refine until every joint moves at most max_step between rows
            times = np.union1d(np.linspace(elapsed, duration, count), knot_times)
            q, _, _ = self.trajectory.sample_many(times, self.start)
            largest = float(np.max(np.abs(np.diff(q, axis=0)))) if len(q) > 1 else 0.0
            if largest <= max_step or count >= _MAX_SAMPLES:
                return q
            count = min(_MAX_SAMPLES, int(math.ceil(count * max(2.0, 1.2 * largest / max_step))))
