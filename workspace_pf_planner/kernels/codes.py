# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Integer codes shared by the compiled kernels and their callers.

IntEnums, which numba compiles as integer constants: kinds stored in the kernels' arrays,
the slots of the descent's counters, and the events and resume codes of ``descend``.
"""

import enum


class JointKind(enum.IntEnum):
    """Kind of a joint in ``Kinematics.joint_kind``."""

    FIXED = 0
    REVOLUTE = 1
    PRISMATIC = 2


class ObstacleKind(enum.IntEnum):
    """Kind of an analytic obstacle in ``Obstacles.kinds``; a negative kind is a mesh."""

    BOX = 0
    CYLINDER = 1
    SPHERE = 2


class Counter(enum.IntEnum):
    """Slots of the descent's counters, an int64 array of four read and written in place."""

    FILLED = 0  # rows of the path filled (accepted configurations, the start included)
    HALVINGS = 1  # halvings of the current step
    STEPS = 2  # steps taken (a halved step counts once)
    STEP_LIMIT = 3  # the steps allowed: the call returns STEPPED at this count


class Event(enum.IntEnum):
    """Why ``descend`` returned: what the caller must do before resuming it."""

    STEPPED = 0  # took the steps it was allowed, or filled its path
    AT_GOAL = 1  # q is within the goal tolerance
    NEAR_GOAL = 2  # q is within the goal-connect distance: the caller tries the straight move
    STALLED = 3  # a local minimum: no step, four halved steps touching, or a stalled window
    NEEDS_VERDICT = 4  # the candidate's spheres could not clear some pairs: FCL decides them
    NEEDS_ROWS = 5  # the caller measures the candidate's rows (mesh obstacles, fixed points)


class Resume(enum.IntEnum):
    """How ``descend`` resumes."""

    FROM_Q = 0  # a new step from the field at q
    CANDIDATE_CLEAR = 1  # the candidate is clear: take it
    CANDIDATE_TOUCHING = 2  # the candidate touches: halve the step
    CANDIDATE_ROWS = 3  # the candidate's rows are given: evaluate it
