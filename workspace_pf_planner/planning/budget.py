# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The time and iteration budget that the phases of one plan share."""

import time

from ..params import PlannerParameters


class Budget:
    """Time and iteration budget shared by the phases of one plan."""

    def __init__(self, params: PlannerParameters, should_stop=None):
        """Start the clock; ``should_stop``, an optional callable, pre-empts when True."""
        self.start = time.perf_counter()
        self.deadline = self.start + params.time_limit
        self.max_iterations = params.max_iterations
        self.iterations = 0
        self.should_stop = should_stop

    def spent(self) -> bool:
        """Return True once the time is up or the plan is pre-empted."""
        return time.perf_counter() >= self.deadline or self.preempted()

    def preempted(self) -> bool:
        """Return True when the caller asks the plan to stop."""
        return self.should_stop is not None and bool(self.should_stop())

    def elapsed(self) -> float:
        """Return the time since the plan began [s]."""
        return time.perf_counter() - self.start
