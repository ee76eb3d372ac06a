# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""What the phases of one plan share: checks, field, goal, budget, random numbers, counters."""

import dataclasses
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..collision.world import CollisionWorld
from ..params import PlannerParameters
from ..model.robot_model import RobotModel
from .budget import Budget
from .control_points import ControlPoints
from .descent import descend
from .field import PotentialField
from .motion_check import MotionChecker
from .pose_goal import PoseTest
from .result import Status


def _counters() -> Dict[str, int]:
    """Return the counters of a plan's search, all zero."""
    return {'descents': 0, 'random_walks': 0, 'tree_nodes': 0, 'repairs': 0}


@dataclasses.dataclass
class Search:
    """One plan's search state, handed to the escapes and the finish.

    ``rng`` is the plan's seeded generator: the phases draw from it in a fixed order, so equal
    seeds give equal paths. ``stats`` counts descents, random walks, tree nodes and repairs.
    """

    motion: MotionChecker
    tool: Optional[ControlPoints]  # the tool's attractive points (control_points)
    field: PotentialField  # toward ``goal``
    goal: np.ndarray  # (n,)
    budget: Budget
    rng: np.random.Generator
    stats: Dict[str, int] = dataclasses.field(default_factory=_counters)
    # A pose goal's further goal configurations (``goal`` is one): the tree's goal roots.
    other_goals: List[np.ndarray] = dataclasses.field(default_factory=list)

    @property
    def params(self) -> PlannerParameters:
        """Return the planner's parameters."""
        return self.motion.params

    @property
    def world(self) -> CollisionWorld:
        """Return the collision world."""
        return self.motion.world

    @property
    def model(self) -> RobotModel:
        """Return the robot model of the planned joints."""
        return self.motion.model

    def descend(self, field_: PotentialField, q0: np.ndarray, goal: np.ndarray,
                max_iterations: Optional[int] = None, pose: Optional[PoseTest] = None,
                contacts: bool = True) -> Tuple[List[np.ndarray], Status]:
        """Return (path, reason) of a descent from ``q0`` on ``field_``, counted in stats."""
        result = descend(field_, q0, goal, self.budget, self.motion, max_iterations, pose,
                         contacts)
        self.stats['descents'] += 1
        return result
