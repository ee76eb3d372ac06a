# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Workspace potential-field planning: descent, escapes, verified and timed paths.

The descent follows τ = Σ Jᵀ F (``field``, docs/METHOD.md); stalls are escaped by random walks
and a bidirectional tree of descents (``escapes``); every returned path is shortcut, verified
on the exact link meshes by conservative advancement, repaired where needed (``finish``) and
timed (``timing``). This module runs a plan: endpoint checks, the phases, the words of the
result.
"""

from dataclasses import replace
from typing import Optional, Tuple

import numpy as np

from ..collision.world import CollisionWorld
from ..execution.limits import joint_limits
from ..execution.interpolation import KinematicState, PointTrajectory
from ..execution.timing import dense_samples, smooth_trajectory
from ..params import PlannerParameters
from .budget import Budget
from .control_points import tool_control_points
from .escapes import escape
from .field import PotentialField
from .finish import finish_path
from .motion_check import MotionChecker
from .pose_goal import PoseGoal
from .pose_search import plan_pose
from .result import PlanResult, Status
from .search import Search

# Largest joint step between the verified samples of the executed spline [rad or m].
EXECUTED_STEP = 0.01


class Planner:
    """Plans collision-free paths for one robot among one set of obstacles."""

    def __init__(self, world: CollisionWorld, params: PlannerParameters):
        """Keep the world and parameters; planned joints come from the world's model."""
        self.world = world
        self.model = world.model
        self.motion = MotionChecker(world, params)
        self.tool_points = tool_control_points(self.model, params)

    @property
    def params(self) -> PlannerParameters:
        """Return the parameters; other parameters take a new Planner (the checks hold them)."""
        return self.motion.params

    def path_valid(self, path: np.ndarray, first: int = 0) -> Tuple[bool, int]:
        """Return (valid, first bad segment) of ``MotionChecker.path_valid``."""
        return self.motion.path_valid(path, first)

    def path_clearance(self, path: np.ndarray) -> float:
        """Return the path's clearance [m] (``MotionChecker.path_clearance``)."""
        return self.motion.path_clearance(path)

    def time_path(self, path: np.ndarray) -> PointTrajectory:
        """Return the points of a verified path, timed as the controller will run them.

        Blended, timed within the limits, and the controller's spline verified as the path
        was (``execution.timing.smooth_trajectory``); the arm rests at ``path[0]`` first.
        """
        params, model = self.params, self.model
        trajectory = smooth_trajectory(path, joint_limits(model, params),
                                       self.motion.executed_check(path), max_step=EXECUTED_STEP,
                                       max_deviation=params.blend_deviation,
                                       point_spacing=params.trajectory_sample_time).trajectory
        # A point timed where the path touches a joint limit can land an ulp past it.
        return replace(trajectory, positions=np.clip(trajectory.positions, model.lower_limits,
                                                     model.upper_limits))

    def trajectory_clearance(self, trajectory: PointTrajectory, start: np.ndarray) -> float:
        """Return a lower bound of the clearance along a trajectory as the controller runs it.

        Args:
            trajectory: the published points.
            start: where the arm rests when it takes them (n,).
        """
        _, samples = dense_samples(trajectory, KinematicState.at_rest(start), EXECUTED_STEP,
                                   float(np.max(np.abs(trajectory.velocities))))
        return self.motion.motion_clearance(samples)

    def plan(self, start: np.ndarray, goal: np.ndarray, should_stop=None,
             measure_clearance: bool = True) -> PlanResult:
        """Plan from ``start`` to ``goal`` (planned-joint vectors).

        Args:
            start: start configuration (n,).
            goal: goal configuration (n,).
            should_stop: optional callable; True pre-empts the plan.
            measure_clearance: measure the reached trajectory's ``min_clearance`` (else NaN):
                the node publishes the trajectory first and measures it after
                (``trajectory_clearance``), a few ms sooner.

        Returns:
            A PlanResult; its path and trajectory, when reached, have been verified.
        """
        params, model = self.params, self.model
        names = model.joint_names
        budget = Budget(params, should_stop)
        start = np.asarray(start, float).reshape(-1)
        goal = np.asarray(goal, float).reshape(-1)
        early = self._check_endpoints(start, goal)
        if early is not None:
            status, message = early
            return PlanResult(status, message, names, start[None].copy(),
                              planning_time=budget.elapsed())
        field_ = PotentialField(self.world, params, goal)
        search = Search(self.motion, self.tool_points, field_, goal, budget,
                        np.random.default_rng(params.random_seed))
        stats = search.stats
        # The shortcut's first check joins the path's ends; where it passes, every descent
        # path ends shortcut to [start, goal]. Checked first, the descent is not needed.
        direct = params.try_direct_motion and self.motion.shortcut_motion_valid(start, goal)
        if direct:
            path, reason = [start.copy(), goal.copy()], Status.REACHED
        else:
            path, reason = search.descend(field_, start, goal)
        if reason != Status.REACHED and params.escape_local_minima and not budget.spent():
            path, reason = escape(search, path)
        if reason == Status.REACHED:
            path, reason = finish_path(search, np.array(path))
        path = np.array(path)
        if reason != Status.REACHED:
            return self._failure(reason, path, goal, budget, stats)
        trajectory = self.time_path(path)
        planning_time = budget.elapsed()
        clearance = self.trajectory_clearance(trajectory, path[0]) if measure_clearance else \
            float('nan')
        length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
        route = 'by the straight joint-space motion, which is free (0 iterations)' \
            if direct else \
            (f'in {budget.iterations} iterations ({stats["descents"]} descents, '
             f'{stats["random_walks"]} random walks, {stats["tree_nodes"]} tree nodes)')
        return PlanResult(
            Status.REACHED, f'goal reached {route}; path of {len(path)} waypoints, '
            f'{length:.3f} rad, {trajectory.duration:.2f} s',
            names, path, budget.iterations, planning_time, clearance, trajectory, length,
            stats)

    def plan_pose(self, start: np.ndarray, goal: PoseGoal, should_stop=None,
                  measure_clearance: bool = True) -> PlanResult:
        """Plan from ``start`` to a pose of the tool, without inverse kinematics.

        The tool's points are pulled to where the pose puts them (``pose_goal``); the
        descent ends on the pose test. Where it stalls, goal configurations are found by
        the tool's attraction from seeds (``pose_search.goal_configurations``) and the plan
        goes to them as a joint goal's, the tree joining any of them. The path, when
        reached, is finished and verified as a joint goal's.

        Args:
            start: start configuration (n,).
            goal: the tool's pose and tolerances.
            should_stop: optional callable; True pre-empts the plan.
            measure_clearance: as for ``plan``.

        Returns:
            A PlanResult with the pose errors at the path's end; ``goal_unreachable`` when
            the pose is outside the arm's reach (said before planning) or no collision-free
            configuration found reaches it.
        """
        return plan_pose(self, start, goal, should_stop, measure_clearance)

    @property
    def tool_link(self) -> Optional[str]:
        """Return the tool's link (that of the last attractive point), or None."""
        if self.tool_points is None:
            return None
        return self.model.link_names[int(self.tool_points.links[0])]

    def _check_endpoints(self, start: np.ndarray, goal: Optional[np.ndarray]
                         ) -> Optional[Tuple[Status, str]]:
        """Return (status, message) when an endpoint is malformed, out of limits or touching.

        ``goal`` None checks the start only (a pose goal).
        """
        problem = self._endpoint_problem('start', start, Status.START_OUT_OF_LIMITS,
                                         Status.START_IN_COLLISION)
        return problem if problem is not None or goal is None else self.goal_problem(goal)

    def goal_problem(self, goal: np.ndarray) -> Optional[Tuple[Status, str]]:
        """Return (status, message) when a goal cannot be planned to from anywhere, or None.

        Malformed, out of the joint limits or in collision: the node says so before it
        stops a moving arm for the goal.
        """
        return self._endpoint_problem('goal', np.asarray(goal, float).reshape(-1),
                                      Status.GOAL_OUT_OF_LIMITS, Status.GOAL_IN_COLLISION)

    def _endpoint_problem(self, label: str, q: np.ndarray, out_of_limits: Status,
                          in_collision: Status) -> Optional[Tuple[Status, str]]:
        model = self.model
        n = model.dof
        if q.shape != (n,):
            return Status.INVALID_INPUT, (f'{label} has {q.size} values but {n} joints are '
                                          f'planned ({list(model.joint_names)})')
        if not np.all(np.isfinite(q)):
            return Status.INVALID_INPUT, f'{label} holds a non-finite value: {q.tolist()}'
        bad = [f'{name}={value:.4f} not in [{lo:.4f}, {hi:.4f}]' for name, value, lo, hi in
               zip(model.joint_names, q, model.lower_limits, model.upper_limits)
               if not lo <= value <= hi]
        if bad:
            return out_of_limits, f'{label} is outside the joint limits: ' + '; '.join(bad)
        if self.world.in_collision(q, exact=True):
            return in_collision, f'{label} configuration is in collision: {self._contact(q)}'
        return None

    def _contact(self, q: np.ndarray) -> str:
        """Return words naming what touches what at ``q``."""
        world = self.world
        parts = []
        for prox in world.obstacle_proximities(q, np.full(len(world.obstacles), 1e-9)):
            parts.append(f'{world.model.link_names[prox.link]} touches obstacle '
                         f'{world.obstacle_names[prox.other]!r}')
        for prox in world.robot.self_proximities(q, 1e-9):
            parts.append(f'{world.model.link_names[prox.link]} touches '
                         f'{world.model.link_names[prox.other]}')
        return '; '.join(parts) or 'the exact meshes touch (the convex hulls do not say where)'

    def _failure(self, reason: Status, path: np.ndarray, goal: np.ndarray, budget: Budget,
                 stats) -> PlanResult:
        """Return the result of a plan that ended short of the goal, with advice."""
        params = self.params
        remaining = float(np.linalg.norm(path[-1] - goal))
        words = {
            Status.LOCAL_MINIMUM: 'stuck in a local minimum of the potential',
            Status.MAX_ITERATIONS: f'iteration limit of {params.max_iterations} reached',
            Status.TIMEOUT: f'time limit of {params.time_limit:g} s reached',
            Status.PREEMPTED: 'pre-empted by a newer request',
        }.get(reason, reason)
        advice = {
            Status.LOCAL_MINIMUM: 'try a larger time_limit, a smaller influence_distance '
                                  'near the goal, or an intermediate goal',
            Status.MAX_ITERATIONS: 'raise max_iterations or step_size',
            Status.TIMEOUT: 'raise time_limit or step_size',
        }.get(reason, '')
        return PlanResult(
            reason, f'{words} {remaining:.3f} rad from the goal after {budget.iterations} '
            f'iterations' + (f'; {advice}' if advice else ''), self.model.joint_names, path,
            budget.iterations, budget.elapsed(), self.motion.path_clearance(path[::10]),
            stats=stats)
