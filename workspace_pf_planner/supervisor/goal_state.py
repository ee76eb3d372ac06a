# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The states a goal passes through, as the ``state`` value of ``~/status`` says them."""

from enum import StrEnum


class GoalState(StrEnum):
    """One step of one goal; the value is the word published on ``~/status``."""

    ACCEPTED = 'accepted'  # taken, with a snapshot of state and obstacles
    PLANNING = 'planning'
    REPLANNING = 'replanning'  # planned again: changed obstacles block its trajectory
    REACHED = 'reached'  # a trajectory to the goal is published
    FAILED = 'failed'  # the planner found no way
    REJECTED = 'rejected'  # refused before planning (bad goal, no robot, no fresh state)
    PREEMPTED = 'preempted'  # a newer goal, a new robot or shutdown made it moot
    BLOCKED = 'blocked'  # changed obstacles collide with the rest of its trajectory
    STOPPED = 'stopped'  # blocked and not replanned: the arm is braked to rest
    EXECUTING = 'executing'  # the joint states follow the published trajectory
    SUCCEEDED = 'succeeded'  # the arm is at rest within the goal tolerance
    ABORTED = 'aborted'  # the arm left the path tolerance or missed the goal time


# States after which the planning of a goal says nothing more (execution may follow).
FINAL_STATES = (GoalState.REACHED, GoalState.FAILED, GoalState.REJECTED, GoalState.PREEMPTED,
                GoalState.STOPPED)
# States after which the execution of a goal says nothing more.
EXECUTION_FINAL_STATES = (GoalState.SUCCEEDED, GoalState.ABORTED)
