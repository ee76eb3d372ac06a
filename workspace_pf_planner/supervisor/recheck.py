# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The re-check of a published trajectory against changed obstacles, and its verdict.

``decide`` is the one place that says what the node publishes after a re-check: nothing
(the rest of the trajectory is clear, or a newer goal is on its way), a stop along the
motion followed by a replan from where the arm comes to rest, or the stop alone when no
trustworthy state is there to replan from.
"""

import enum
from typing import FrozenSet, List, NamedTuple, Optional, Sequence

from ..exceptions import PlannerError
from ..execution.commanded import CommandedMotion
from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import Obstacle
from ..collision.world import CollisionWorld
from ..planning.planner import Planner
from ..model.robot_model import RobotModel
from .goal_state import GoalState
from .goals import Goal, Refusal

# Largest joint step between the re-checked samples of the controller's spline [rad or m].
REMAINDER_STEP = 0.01


class Published(NamedTuple):
    """The trajectory last published for a goal, as the re-check needs it."""

    goal: Goal
    model: RobotModel  # the planning model (planned and held joints)
    motion: CommandedMotion  # the trajectory as the controller runs it
    fingerprint: int  # of the obstacles it was last checked against
    checked: FrozenSet[int] = frozenset()  # their ``obstacle_key``s: the rest misses them


def obstacle_key(o: Obstacle) -> int:
    """Return a hash of one obstacle's name, shape and pose."""
    return hash((o.name, o.kind, o.T_world_obstacle.tobytes(), tuple(o.size), o.radius,
                 o.length, o.mesh_path, tuple(o.mesh_scale)))


def obstacles_fingerprint(obstacles: Sequence[Obstacle]) -> int:
    """Return a hash of obstacles' shapes and poses: equal obstacles, equal fingerprints."""
    return hash(tuple(obstacle_key(o) for o in obstacles))


def checked_against(published: Published, obstacles: Sequence[Obstacle], fingerprint: int
                    ) -> Published:
    """Return ``published`` as known to miss ``obstacles`` (of ``fingerprint``) too."""
    keys = frozenset(obstacle_key(o) for o in obstacles)
    return published._replace(fingerprint=fingerprint, checked=keys)


def unchecked(published: Published, obstacles: Sequence[Obstacle]) -> List[Obstacle]:
    """Return the obstacles the rest of ``published`` is not known to miss: new or moved.

    The rest was verified against every obstacle in ``published.checked``; one removed
    cannot block it, so only these need a check.
    """
    return [o for o in obstacles if obstacle_key(o) not in published.checked]


class Verdict(enum.Enum):
    """What a re-check found, and so what the node does."""

    FINISHED = 'finished'  # the trajectory has run out: forget it
    UNCHANGED = 'unchanged'  # the obstacles are those it was checked against
    CLEAR = 'clear'  # the rest of it is still free: keep going
    SUPERSEDED = 'superseded'  # blocked, but a newer goal is already on its way
    REPLAN = 'replan'  # blocked: plan the goal again from the current state
    STOP = 'stop'  # blocked and no state to replan from: stop the robot


def first_look(published: Published, fingerprint: int, now: float) -> Optional[Verdict]:
    """Return the verdict that needs no collision check, or None when one must be made.

    Args:
        published: the trajectory last published.
        fingerprint: of the obstacles now known.
        now: the time, on the clock of ``published.motion`` [s].
    """
    if now > published.motion.end_time:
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

    def prepare(self, model: RobotModel) -> None:
        """Build the geometry of ``model`` unless it is built: seconds for a robot's meshes.

        Done when a trajectory goes out, so that the first obstacle change on it is checked,
        and the arm stopped, without waiting for it.
        """
        if self._model is not model:
            self._geometry = RobotGeometry(model, (), self_collision=False)
            self._model = model

    def check(self, published: Published, obstacles: Sequence[Obstacle], now: float,
              warn) -> bool:
        """Return whether the motion from ``now`` [s] to its end misses the obstacles.

        The motion is the controller's spline, sampled at most ``REMAINDER_STEP`` apart in
        every joint; the verification checks the straight moves between the samples.
        Obstacles that cannot be checked count as blocking; ``warn`` is told why.
        """
        self.prepare(published.model)
        remaining = published.motion.samples_from(now, REMAINDER_STEP)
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
           now: float) -> Decision:
    """Return what a re-check makes the node publish.

    Args:
        published: the trajectory that was checked.
        free: whether the rest of it misses the obstacles now known.
        stale: whether a newer goal was accepted or waits.
        refusal: why a replan could not start now (no fresh state), or None.
        now: the time, on the clock of ``published.motion`` [s].
    """
    seq = published.goal.seq
    if free:
        return Decision(Verdict.CLEAR)
    if stale:
        return Decision(Verdict.SUPERSEDED)
    if refusal is not None:
        # No trustworthy state to replan from: the arm is braked to rest along its motion.
        return Decision(Verdict.STOP, GoalState.STOPPED, refusal.status,
                        f'goal {seq}: the obstacles changed and now collide with the rest of '
                        f'its trajectory, and it cannot be replanned: {refusal.message}; '
                        f'braking to rest along its motion')
    motion = published.motion
    return Decision(Verdict.REPLAN, GoalState.BLOCKED, 'obstacles_changed',
                    f'goal {seq}: the obstacles changed and now collide with the rest of its '
                    f'trajectory (at {now - motion.took_effect:.2f} s of '
                    f'{motion.trajectory.duration:.2f} s); braking to rest along its motion, '
                    f'then replanning from there')
