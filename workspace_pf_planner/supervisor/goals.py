# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""One goal's life in the node: its snapshot, admission, pre-emption and what it ends with.

Each function returns the words the node publishes; the node converts and publishes them.
"""

from typing import Dict, FrozenSet, Mapping, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from ..exceptions import InputError
from ..collision.shapes import Obstacle
from ..params import PlannerParameters
from ..model.robot_model import RobotModel
from ..planning.pose_goal import PoseGoal
from .goal_state import GoalState


class Goal(NamedTuple):
    """Everything one plan needs, taken at once when the goal arrived."""

    seq: int
    positions: Dict[str, float]  # goal, by name
    state: Dict[str, float]  # joint state, by name
    obstacles: Tuple[Obstacle, ...]  # in the planning frame
    params: PlannerParameters
    model: RobotModel
    model_version: int
    description_version: int  # robot descriptions received when the goal arrived
    replan: bool = False  # re-planned because obstacles now block its trajectory
    disabled_pairs: FrozenSet[Tuple[str, str]] = frozenset()  # the SRDF's, by link name
    pose: Optional[PoseGoal] = None  # a pose goal of the tool (``positions`` is then empty)


class Refusal(NamedTuple):
    """Why a goal is not planned: the status word and the words."""

    status: str
    message: str


class Announcement(NamedTuple):
    """One status of a goal: its state, the status word and the words."""

    state: GoalState
    status: str
    message: str


def refusal(model: Optional[RobotModel], model_error: str, positions: Mapping[str, float],
            state_age: float, state_timeout: float, state_topic: str) -> Optional[Refusal]:
    """Return why a goal cannot be planned now, or None.

    Args:
        model: the robot model, None while there is none.
        model_error: why there is none.
        positions: the joint state by name (empty before the first).
        state_age: how old the newest joint state is [s].
        state_timeout: the oldest joint state a goal starts from; 0: any [s].
        state_topic: the joint state topic's name, for the words.
    """
    if model is None:
        return Refusal('no_robot_model', model_error)
    if not positions:
        return Refusal('no_joint_state', f'no joint state received yet on {state_topic}')
    if state_timeout > 0 and state_age > state_timeout:
        return Refusal('stale_joint_state', f'the newest joint state is {state_age:.2f} s old '
                                            f'(joint_state_timeout {state_timeout} s)')
    return None


def accepted(goal: Goal) -> Announcement:
    """Return the status of a goal taken for planning."""
    target = f'a pose of {goal.pose.link or "the tool"}' if goal.pose is not None else \
        f'{len(goal.positions)} joints'
    return Announcement(GoalState.ACCEPTED, 'accepted',
                        f'goal {goal.seq} accepted: {target}, {len(goal.obstacles)} obstacles')


def superseded(old: Optional[Goal], new_seq: int) -> Optional[Announcement]:
    """Return the status of a waiting goal that a newer one replaced, if one did."""
    if old is None or old.seq == new_seq:
        return None
    return Announcement(GoalState.PREEMPTED, 'preempted',
                        f'superseded by goal {new_seq} before planning started')


def planning(goal: Goal) -> Announcement:
    """Return the status that planning of ``goal`` begins."""
    if goal.replan:
        return Announcement(GoalState.REPLANNING, 'obstacles_changed',
                            f'planning goal {goal.seq} again from the current state')
    return Announcement(GoalState.PLANNING, 'planning', f'planning goal {goal.seq}')


def plan_is_moot(goal: Goal, closing: bool, latest_accepted: int,
                 description_version: int) -> bool:
    """Return whether a newer goal, a new robot or shutdown makes this plan moot."""
    return (closing or latest_accepted != goal.seq
            or description_version != goal.description_version)


def moot_reason(goal: Goal, closing: bool, latest_accepted: int,
                description_version: int) -> str:
    """Return the words of why a plan stopped (see ``plan_is_moot``)."""
    if closing:
        return 'the node is shutting down'
    if description_version != goal.description_version:
        return 'abandoned: a new robot description arrived'
    return f'pre-empted by goal {latest_accepted}'


def start_configuration(goal: Goal, joint_names: Sequence[str]) -> np.ndarray:
    """Return the planned joints' start (n,) from the goal's joint state.

    Raises:
        InputError: the joint state lacks a planned joint.
    """
    missing = [n for n in joint_names if n not in goal.state]
    if missing:
        raise InputError(f'the joint state has no position for planned joints {missing}')
    return np.array([goal.state[n] for n in joint_names])


class Unreached(NamedTuple):
    """What a plan that did not reach its goal makes the node say."""

    announcement: Announcement
    log: str  # the warning logged


def unreached(goal: Goal, result) -> Unreached:
    """Return the status of a plan that did not reach its goal.

    A replan starts where the brake brings the arm to rest, so a failed one leaves it
    there: nothing more is published.
    """
    if goal.replan:
        message = (f'goal {goal.seq}: the changed obstacles block the trajectory and no new '
                   f'plan was found ({result.status}: {result.message}); the arm stays where '
                   f'the brake brings it to rest')
        return Unreached(Announcement(GoalState.STOPPED, result.status, message), message)
    return Unreached(Announcement(GoalState.FAILED, result.status, result.message),
                     f'goal {goal.seq}: {result.status}: {result.message}')


def reached(goal: Goal, result, stamp: Tuple[int, int], published_at: float
            ) -> Tuple[Announcement, Dict[str, str]]:
    """Return the status of a reached plan and its extra values.

    Args:
        goal: the goal.
        result: its PlanResult, with the clearance measured.
        stamp: (sec, nanosec) of the published trajectory's header (0: start on receipt).
        published_at: when it was published, on the node's clock [s].
    """
    message = result.message
    extra = {'trajectory_stamp': f'{stamp[0]}.{stamp[1]:09d}',
             'published_at': f'{published_at:.9f}'}
    if goal.replan:
        message = f'replanned around the changed obstacles: {message}'
        extra['replanned'] = 'true'
    if goal.pose is not None:
        extra['goal_position_error'] = f'{result.goal_position_error:.6f}'
        extra['goal_orientation_error'] = f'{result.goal_orientation_error:.6f}'
    return Announcement(GoalState.REACHED, result.status, message), extra


def reached_summary(goal: Goal, result) -> str:
    """Return the log line of a reached plan: times, points and clearance."""
    return (f'goal {goal.seq}: reached{" (replanned)" if goal.replan else ""}; planning '
            f'{result.planning_time * 1e3:.1f} ms, {result.trajectory.duration:.2f} s '
            f'trajectory of {len(result.trajectory.times)} points, min clearance '
            f'{result.min_clearance:.3f} m')


def execution(seq: int, status) -> Announcement:
    """Return the status of an execution step (``execution.monitor.ExecutionStatus``)."""
    state = GoalState(status.state)
    words = {GoalState.EXECUTING: f'goal {seq}: the arm follows the trajectory',
             GoalState.SUCCEEDED: f'goal {seq}: {status.reason}',
             GoalState.ABORTED: f'goal {seq}: {status.reason}'}
    return Announcement(state, status.state, words[state])
