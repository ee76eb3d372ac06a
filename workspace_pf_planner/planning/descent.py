# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Driving the compiled descent (``kernels.descend``) on a potential field.

The compiled loop takes the steps; it hands back to Python what FCL, the search's motion check
and the budget decide.
"""

from typing import List, Optional, Tuple

import numpy as np

from .. import kernels
from .budget import Budget
from .field import NO_ROWS, PotentialField
from .motion_check import MotionChecker
from .pose_goal import PoseTest
from .result import Status

# Steps of one call of the compiled descent between the budget's checks (a few ms).
DESCENT_CHUNK = 100
# Least damping λ of a pose goal's metric step: the tool's points leave the metric singular
# (rank 6 or 3), and less damping lets the rest of τ (repulsion) make the step jump.
POSE_DAMPING = 0.01


def descend(field_: PotentialField, q0: np.ndarray, goal: np.ndarray, budget: Budget,
            motion: MotionChecker, max_iterations: Optional[int] = None,
            pose: Optional[PoseTest] = None, contacts: bool = True
            ) -> Tuple[List[np.ndarray], Status]:
    """Descend on τ from ``q0`` (normalized steps); return (path, reason).

    With ``pose``, the goal is that pose of the tool: the descent ends where the compiled
    loop finds it within the tolerances (no straight move; ``goal`` is then only typed).
    Without ``contacts`` every candidate counts as clear (the forces alone keep the robot off
    the obstacles): the goal-configuration search's descents through obstacles, whose ends
    are checked exactly; never a path.

    Stops at the goal (``reached``, after a checked straight move once within
    ``goal_connect_distance``), on a stall (``local_minimum``), or when the budget ends.
    The steps are taken by the compiled loop (``kernels.descend``, up to
    DESCENT_CHUNK steps a call); it returns here for what needs Python: FCL's verdict on
    pairs the spheres could not clear, measured rows, the straight move, the budget.
    ``motion`` holds the planner's parameters and its search check.
    """
    params, model, world = motion.params, motion.model, motion.world
    n = model.dof
    goal = np.ascontiguousarray(goal, dtype=float)
    limit = max_iterations if max_iterations is not None else params.max_iterations
    allowed = max(min(limit, budget.max_iterations - budget.iterations), 0)
    path = np.empty((min(allowed, DESCENT_CHUNK) + 1, n))  # grown as the steps need
    path[0] = q0
    counters = np.array([1, 0, 0, 0], dtype=np.int64)
    slot = kernels.Counter  # the counters' slots
    q = np.array(q0, dtype=float)
    tau, _, metric, _ = field_.evaluate(q)
    state = kernels.DescentState(q, np.ascontiguousarray(tau), np.ascontiguousarray(metric),
                                 np.empty(n), np.empty(n), np.empty((n, n)), np.empty(n))
    candidate = state.candidate

    def taken():
        """Return the accepted configurations, apart from the buffer."""
        return list(path[:counters[slot.FILLED]].copy())

    def settings(connect_below):
        """Return kernels.descend's settings; a failed straight move is retried 30 % closer."""
        return kernels.Settings(
            model.lower_limits, model.upper_limits, float(params.step_size),
            bool(params.use_metric),
            float(params.metric_damping) if pose is None else
            max(float(params.metric_damping), POSE_DAMPING),
            float(params.goal_tolerance), float(params.goal_connect_distance),
            connect_below, int(params.stall_window), world.has_mesh_obstacles,
            *(pose or ()))

    current = settings(np.inf)
    extra = NO_ROWS
    resume = kernels.FROM_Q
    while True:
        if resume == kernels.FROM_Q:
            if budget.spent():
                return taken(), Status.PREEMPTED if budget.preempted() else Status.TIMEOUT
            if counters[slot.STEPS] >= allowed:
                return taken(), Status.MAX_ITERATIONS
            counters[slot.STEP_LIMIT] = min(counters[slot.STEPS] + DESCENT_CHUNK, allowed)
            if counters[slot.FILLED] + DESCENT_CHUNK > len(path):
                path = np.concatenate([path, np.empty((len(path), n))])
        steps = int(counters[slot.STEPS])
        event, elements, columns, self_pairs = kernels.descend(
            resume, state, path, counters, goal, current, model.kernel_kinematics,
            field_.kernel_field, extra)
        budget.iterations += int(counters[slot.STEPS]) - steps
        resume = kernels.FROM_Q
        if event == kernels.AT_GOAL and pose is not None:
            return taken(), Status.REACHED
        if event == kernels.AT_GOAL:
            return taken() + [goal.copy()], Status.REACHED
        if event == kernels.NEAR_GOAL:
            current = settings(0.7 * float(np.linalg.norm(goal - q)))
            if motion.search_motion_valid(q, goal, motion.search_resolution):
                return taken() + [goal.copy()], Status.REACHED
        elif event == kernels.STALLED:
            return taken(), Status.LOCAL_MINIMUM
        elif event == kernels.NEEDS_ROWS:
            extra, touching = field_.measured_rows(candidate)
            resume = kernels.CANDIDATE_TOUCHING if touching and contacts else \
                kernels.CANDIDATE_ROWS
        elif event == kernels.NEEDS_VERDICT:
            touching = contacts and world.sphere_contact(candidate, elements, columns,
                                                         self_pairs)
            resume = kernels.CANDIDATE_TOUCHING if touching else kernels.CANDIDATE_CLEAR
