# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-exports of ``planning``: the names other modules imported from here."""

from .planning.budget import Budget as _Budget  # noqa: F401
from .planning.control_points import (  # noqa: F401
    attractive_control_points, ControlPoints, default_attractive_links,
    repulsive_control_points)
from .planning.field import PotentialField  # noqa: F401
from .planning.planner import Planner  # noqa: F401
from .planning.result import PlanResult, Status  # noqa: F401
from .planning.warmup import load_compiled_kernels  # noqa: F401

REACHED = Status.REACHED
LOCAL_MINIMUM = Status.LOCAL_MINIMUM
MAX_ITERATIONS = Status.MAX_ITERATIONS
TIMEOUT = Status.TIMEOUT
START_IN_COLLISION = Status.START_IN_COLLISION
GOAL_IN_COLLISION = Status.GOAL_IN_COLLISION
START_OUT_OF_LIMITS = Status.START_OUT_OF_LIMITS
GOAL_OUT_OF_LIMITS = Status.GOAL_OUT_OF_LIMITS
INVALID_INPUT = Status.INVALID_INPUT
PREEMPTED = Status.PREEMPTED
