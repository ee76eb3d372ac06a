# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The outcome of a plan: its status word and the PlanResult that carries it."""

from dataclasses import dataclass, field
import enum
from typing import Dict, Optional, Tuple

import numpy as np

from ..execution.interpolation import PointTrajectory


class Status(enum.StrEnum):
    """A plan's status: the words of result dicts, JSON files and the node's status topic.

    A ``str`` enum, so ``Status.REACHED == 'reached'`` and it formats and serializes as the
    word itself.
    """

    REACHED = 'reached'
    LOCAL_MINIMUM = 'local_minimum'
    MAX_ITERATIONS = 'max_iterations'
    TIMEOUT = 'timeout'
    START_IN_COLLISION = 'start_in_collision'
    GOAL_IN_COLLISION = 'goal_in_collision'
    START_OUT_OF_LIMITS = 'start_out_of_limits'
    GOAL_OUT_OF_LIMITS = 'goal_out_of_limits'
    GOAL_UNREACHABLE = 'goal_unreachable'  # a pose goal that no free configuration reaches
    INVALID_INPUT = 'invalid_input'
    PREEMPTED = 'preempted'


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one plan, in the words of docs/SCENE_FORMAT.md."""

    status: Status
    message: str
    joint_names: Tuple[str, ...]
    path: np.ndarray  # (N, n) configurations from start to end
    iterations: int = 0
    planning_time: float = 0.0  # [s]
    min_clearance: float = float('nan')  # [m]
    # The points published, after the start at rest at path[0] (time 0).
    trajectory: Optional[PointTrajectory] = None
    path_length: float = 0.0  # joint space [rad]
    stats: Dict[str, float] = field(default_factory=dict)
    # A pose goal's errors at the path's end (NaN for a joint goal).
    goal_position_error: float = float('nan')  # [m]
    goal_orientation_error: float = float('nan')  # [rad]

    @property
    def reached(self) -> bool:
        """Return True when the path ends at the goal."""
        return self.status == Status.REACHED
