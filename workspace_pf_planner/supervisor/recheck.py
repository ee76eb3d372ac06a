# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The re-check of a published trajectory against changed obstacles, and its verdict.

``decide`` is the one place that says what the node publishes after a re-check: nothing
(the rest of the trajectory is clear, or a newer goal is on its way), a replan from the
current state, or a stop when no trustworthy state is there to replan from.
"""

import enum
from typing import NamedTuple, Optional, Sequence

import numpy as np

from ..exceptions import PlannerError
from ..geometry import CollisionWorld, Obstacle, RobotGeometry
from ..planner import Planner
from ..robot_model import RobotModel
from .goal_state import GoalState
from .goals import Goal, Refusal


class Published(NamedTuple):
    """The trajectory last published, as the re-check needs it."""

    goal: Goal
    model: RobotModel  # the planning model (planned and held joints)
    times: np.ndarray  # (M,) [s]
    positions: np.ndarray  # (M, n)
    start: float  # time.monotonic() of publication [s]
    fingerprint: int  # of the obstacles it was last checked against


def obstacles_fingerprint(obstacles: Sequence[Obstacle]) -> int:
    """Return a hash of obstacles' shapes and poses: equal obstacles, equal fingerprints."""
    return hash(tuple((o.name, o.kind, o.T_world_obstacle.tobytes(), tuple(o.size),
                       o.radius, o.length, o.mesh_path, tuple(o.mesh_scale))
                      for o in obstacles))


def remaining_path(times: np.ndarray, positions: np.ndarray, elapsed: float) -> np.ndarray:
    """Return the configurations (K, n) of a trajectory from time ``elapsed`` [s] to its end.

    The first row is the trajectory interpolated at ``elapsed``; then the later points.
    """
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float).reshape(len(times), -1)
    if elapsed >= times[-1]:
        return positions[-1:].copy()
    elapsed = max(float(elapsed), float(times[0]))
    now = np.array([np.interp(elapsed, times, positions[:, j])
                    for j in range(positions.shape[1])])
    return np.vstack([now[None], positions[times > elapsed]])


class Verdict(enum.Enum):
    """What a re-check found, and so what the node does."""

    FINISHED = 'finished'  # the trajectory has run out: forget it
    UNCHANGED = 'unchanged'  # the obstacles are those it was checked against
    CLEAR = 'clear'  # the rest of it is still free: keep going
    SUPERSEDED = 'superseded'  # blocked, but a newer goal is already on its way
    REPLAN = 'replan'  # blocked: plan the goal again from the current state
    STOP = 'stop'  # blocked and no state to replan from: stop the robot


def first_look(published: Published, fingerprint: int, elapsed: float) -> Optional[Verdict]:
    """Return the verdict that needs no collision check, or None when one must be made.

    Args:
        published: the trajectory last published.
        fingerprint: of the obstacles now known.
        elapsed: time since its publication [s].
    """
    if elapsed > published.times[-1]:
        return Verdict.FINISHED
    if fingerprint == published.fingerprint:
        return Verdict.UNCHANGED
    return None


class RemainderCheck:
    """Whether the rest of a trajectory is free, on a robot geometry of its own.

    RobotGeometry is not thread-safe, so the re-check never shares the planner's; it is
    rebuilt only when the published trajectory's model changes.
    """

    def __init__(self):
        """Start without a geometry."""
        self._model: Optional[RobotModel] = None
        self._geometry: Optional[RobotGeometry] = None

    def check(self, published: Published, obstacles: Sequence[Obstacle], elapsed: float,
              warn) -> bool:
        """Return whether the trajectory from ``elapsed`` [s] to its end misses the obstacles.

        Obstacles that cannot be checked count as blocking; ``warn`` is told why.
        """
        if self._model is not published.model:
            self._geometry = RobotGeometry(published.model, (), self_collision=False)
            self._model = published.model
        remaining = remaining_path(published.times, published.positions, elapsed)
        try:
            world = CollisionWorld(self._geometry, obstacles)
            valid, _ = Planner(world, published.goal.params).path_valid(remaining)
        except PlannerError as error:
            warn(f'goal {published.goal.seq}: re-check failed: {error}')
            return False
        return valid


class Decision(NamedTuple):
    """What the node publishes after a re-check that found the trajectory blocked."""

    verdict: Verdict
    state: Optional[GoalState] = None  # the goal's status, when one is published
    status: str = ''
    message: str = ''


def decide(published: Published, free: bool, stale: bool, refusal: Optional[Refusal],
           elapsed: float) -> Decision:
    """Return what a re-check makes the node publish.

    Args:
        published: the trajectory that was checked.
        free: whether the rest of it misses the obstacles now known.
        stale: whether a newer goal was accepted or waits.
        refusal: why a replan could not start now (no fresh state), or None.
        elapsed: time since its publication [s].
    """
    seq = published.goal.seq
    if free:
        return Decision(Verdict.CLEAR)
    if stale:
        return Decision(Verdict.SUPERSEDED)
    if refusal is not None:
        # No trustworthy state to hold or replan from: an empty trajectory, which trajectory
        # controllers take as "stop and hold where you are".
        return Decision(Verdict.STOP, GoalState.STOPPED, refusal.status,
                        f'goal {seq}: the obstacles changed and now collide with the rest of '
                        f'its trajectory, and it cannot be replanned: {refusal.message}; '
                        f'published an empty trajectory (stop)')
    return Decision(Verdict.REPLAN, GoalState.BLOCKED, 'obstacles_changed',
                    f'goal {seq}: the obstacles changed and now collide with the rest of its '
                    f'trajectory (at {elapsed:.2f} s of {published.times[-1]:.2f} s); '
                    f'replanning from the current state')
