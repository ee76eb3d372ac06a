# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's two worker threads: planning (descriptions, geometry, goals) and re-checking.

``GoalRunning`` is the part of ``PlannerNode`` that runs in those threads; it shares the
node's state and lock (see ``node.py``) and asks ``workspace_pf_planner.supervisor`` what to
say, when a geometry serves again, and whether a blocked trajectory is replanned or stopped.
"""

import dataclasses
import time
from typing import Optional, Tuple

import numpy as np

from ..exceptions import PlannerError
from ..geometry import CollisionWorld, RobotGeometry
from ..planner import load_compiled_kernels, Planner, PREEMPTED
from ..robot_model import RobotModel
from ..supervisor import descriptions, goals
from ..supervisor.goal_state import GoalState
from ..supervisor.goals import Goal
from ..supervisor.rate_limited_log import log_cause
from ..supervisor.recheck import (decide, first_look, obstacles_fingerprint, Published,
                                  Verdict)
from . import conversions as conv
from .visualization import result_markers

# How often the idle planning thread looks whether the joint state calls for another robot
# geometry (held joints moved, a new model), built then instead of at the next goal [s].
PREPARE_INTERVAL = 0.1


class GoalRunning:
    """The planning and re-check threads of ``PlannerNode`` (a mixin of it)."""

    # --- the planning thread ------------------------------------------------------------

    def _work(self) -> None:
        while True:
            with self._lock:
                self._lock.wait_for(lambda: self._closing or self._description is not None
                                    or self._pending is not None, timeout=PREPARE_INTERVAL)
                if self._closing:
                    return
                description, self._description = self._description, None
                goal = preparation = None
                if description is None:
                    goal, self._pending = self._pending, None
                    if goal is None:
                        preparation = self._preparation()
                        if preparation is None:
                            continue
                self._working = True
            try:
                if description is not None:
                    self._load_model(description)
                if goal is not None:
                    self._run_goal(goal)
                if preparation is not None:
                    self._prepare(preparation)
            except Exception as error:  # The thread must outlive any bug; say what broke.
                if self._closing:
                    return  # the node is gone (a compile outlasted destroy_node's wait)
                self.get_logger().error(f'planning thread: {type(error).__name__}: {error}')
                if goal is not None:
                    self._publish_status(GoalState.FAILED, goal.seq, 'internal_error',
                                         f'{type(error).__name__}: {error}')
            finally:
                with self._lock:
                    self._working = False

    def _load_kernels(self) -> None:
        """Load (or, after an install, compile) the compiled kernels; say how long it took.

        Its own thread, started with the node: descriptions and joint states are taken
        meanwhile, and a goal that comes first waits in its plan for numba's compiler.
        """
        began = time.monotonic()
        try:
            load_compiled_kernels()
        except Exception as error:  # the plans then load them, and fail alike if broken
            if not self._closing:
                self.get_logger().error(f'compiled kernels: {type(error).__name__}: {error}')
            return
        if not self._closing:
            self.get_logger().info(
                f'compiled kernels ready in {time.monotonic() - began:.1f} s (numba: the '
                'first start after an install compiles them, later starts load them)')

    def _load_model(self, description: descriptions.Description) -> None:
        """Parse a robot description (planning thread); goals then use it."""
        parsed = descriptions.parse_description(description)
        model = parsed.model
        with self._lock:
            self._model, self._model_error = model, parsed.message
            self._model_version += 1
            if model is not None:
                self._last_raw.clear()
                self._positions = {n: p for n, p in self._positions.items()
                                   if n in model.variable_names}
        if model is None:
            self._log('error', log_cause('robot_description', parsed.error), parsed.message)
            return
        self.get_logger().info(descriptions.model_summary(model, description.source))
        # The idle thread builds the planning geometry next (_preparation), loading the
        # meshes, hulls and covers and sampling the self-collision pairs before a goal.

    def _preparation(self) -> Optional[Goal]:
        """Return a goal-less snapshot whose planning geometry is not built yet (under the lock).

        None when there is no model or joint state yet, or the geometry for the current
        ones is built (or failed to build: the goals then say why).
        """
        if self._model is None or not self._positions:
            return None
        snapshot = self._snapshot(0, {}, ())
        return snapshot if self._geometry_cache.needs_build(snapshot) else None

    def _prepare(self, snapshot: Goal) -> None:
        """Build the planning geometry for a joint state before a goal needs it."""
        try:
            self._planning_world(snapshot)
        except PlannerError as error:  # each goal then refuses with this reason
            self._geometry_cache.failed(snapshot)
            # Rate-limited: held joints that keep moving ask for a new geometry each time.
            self._log('warning', log_cause('robot_geometry', str(error)),
                      f'robot geometry: {error}')

    def _planning_world(self, goal: Goal) -> Tuple[RobotModel, RobotGeometry]:
        """Return the model with the goal's planned and held joints, and its geometry."""
        model, geometry, sampling = self._geometry_cache.get(goal)
        if sampling is not None:
            self.get_logger().info(sampling.message())
            if sampling.unknown_links:
                self._log('warning', 'srdf:unknown_links',
                          f'the SRDF names links the robot does not have: '
                          f'{sampling.unknown_links} (is it for another robot?); its pairs of '
                          'them are ignored')
        return model, geometry

    def _current_goal(self, goal: Goal) -> Optional[Goal]:
        """Return the goal with the robot model parsed since it arrived, None without one.

        Obstacles in link frames are placed again with that model.
        """
        with self._lock:
            if goal.model_version == self._model_version:
                return goal
            if self._model is None:
                return None
            obstacles, _ = self._store.snapshot(time.monotonic(), self._resolver())
            return goal._replace(model=self._model, model_version=self._model_version,
                                 obstacles=tuple(obstacles))

    def _moot(self, goal: Goal) -> bool:
        return goals.plan_is_moot(goal, self._closing, self._latest_accepted,
                                  self._description_version)

    def _say_moot(self, goal: Goal, result=None) -> None:
        reason = goals.moot_reason(goal, self._closing, self._latest_accepted,
                                   self._description_version)
        self._publish_status(GoalState.PREEMPTED, goal.seq, PREEMPTED, reason, result)

    def _run_goal(self, goal: Goal) -> None:
        if self._moot(goal):
            self._say_moot(goal)
            return
        current = self._current_goal(goal)
        if current is None:
            self._reject(goal.seq, 'no_robot_model', self._model_error)
            return
        goal = current
        self._say(goal.seq, goals.planning(goal))
        try:
            model, geometry = self._planning_world(goal)
            q_goal = None if goal.pose is not None else conv.goal_configuration(
                goal.positions, model.joint_names, model.variable_names)
            start = goals.start_configuration(goal, model.joint_names)
            world = CollisionWorld(geometry, goal.obstacles)
            planner = Planner(world, goal.params)
        except PlannerError as error:
            self._reject(goal.seq, 'invalid_input', str(error))
            return
        if goal.pose is not None:
            result = planner.plan_pose(start, goal.pose, should_stop=lambda: self._moot(goal),
                                       measure_clearance=False)
            q_goal = result.path[-1]
        else:
            result = planner.plan(start, q_goal, should_stop=lambda: self._moot(goal),
                                  measure_clearance=False)
        if result.status == PREEMPTED or (not result.reached and self._moot(goal)):
            self._say_moot(goal, result)
            return
        if result.reached:
            self._publish_reached(goal, model, planner, result)
        else:
            self._publish_unreached(goal, model, start, result)
        if self._settings.publish_markers:
            self._markers_pub.publish(result_markers(world, goal.params, start, q_goal, result,
                                                     self.get_clock().now().to_msg()))

    def _publish_reached(self, goal: Goal, model: RobotModel, planner: Planner, result) -> None:
        trajectory = conv.trajectory_to_msg(result, self.get_clock().now().to_msg(),
                                            model.root_link)
        with self._lock:
            self._published = Published(
                goal, model, np.asarray(result.trajectory.times),
                np.asarray(result.trajectory.positions), time.monotonic(),
                obstacles_fingerprint(goal.obstacles))
            self._lock.notify_all()
        self._trajectory_pub.publish(trajectory)
        # Measured once the trajectory is out: the status reports it, the robot need not
        # wait for it.
        result = dataclasses.replace(result, min_clearance=planner.path_clearance(
            result.trajectory.positions))
        stamp = trajectory.header.stamp
        announcement, extra = goals.reached(goal, result, (stamp.sec, stamp.nanosec))
        self._say(goal.seq, announcement, result, extra)
        self.get_logger().info(goals.reached_summary(goal, result))

    def _publish_unreached(self, goal: Goal, model: RobotModel, start: np.ndarray,
                           result) -> None:
        outcome = goals.unreached(goal, result)
        if outcome.hold:
            self._trajectory_pub.publish(conv.hold_trajectory_msg(
                model.joint_names, start, self.get_clock().now().to_msg(), model.root_link))
            with self._lock:
                self._published = None
        self._say(goal.seq, outcome.announcement, result)
        self.get_logger().warning(outcome.log)

    # --- the re-check thread ------------------------------------------------------------

    def _watch(self) -> None:
        seen = -1
        while True:
            with self._lock:
                self._lock.wait_for(lambda: self._closing or (
                    self._published is not None and self._obstacle_version != seen))
                if self._closing:
                    return
                seen = self._obstacle_version
            try:
                self._recheck()
            except Exception as error:  # The thread must outlive any bug; say what broke.
                self.get_logger().error(f're-check thread: {type(error).__name__}: {error}')
            interval = self._settings.recheck_interval
            with self._lock:  # At most one re-check per interval, however fast markers come.
                self._lock.wait_for(lambda: self._closing, timeout=interval or 1.0)

    def _recheck(self) -> None:
        """Check the rest of the published trajectory against the obstacles now known."""
        with self._lock:
            published = self._published
            if published is None or not self._settings.recheck_interval:
                return
            now = time.monotonic()
            obstacles, _ = self._store.snapshot(now, self._resolver())
            fingerprint = obstacles_fingerprint(obstacles)
        elapsed = now - published.start
        verdict = first_look(published, fingerprint, elapsed)
        if verdict is Verdict.FINISHED:
            with self._lock:  # Done: the trajectory has nothing left to check.
                if self._published is published:
                    self._published = None
            return
        if verdict is Verdict.UNCHANGED:
            return
        free = self._remainder.check(published, obstacles, elapsed, self.get_logger().warning)
        goal = published.goal
        with self._lock:
            if self._published is not published:
                return  # A newer trajectory was published meanwhile.
            stale = self._latest_accepted != goal.seq or self._pending is not None
            # A replan needs a fresh state to start from, as a new goal does.
            refusal = None if free or stale else self._refusal()
            decision = decide(published, free, stale, refusal, elapsed)
            if decision.verdict is Verdict.CLEAR:
                self._published = published._replace(fingerprint=fingerprint)
                return
            self._published = None
            if decision.verdict is Verdict.REPLAN:
                self._pending = goal._replace(state=dict(self._positions),
                                              obstacles=tuple(obstacles), replan=True)
                self._lock.notify_all()
        if decision.verdict is Verdict.STOP:
            self._trajectory_pub.publish(conv.stop_trajectory_msg(
                published.model.joint_names, self.get_clock().now().to_msg(),
                published.model.root_link))
        if decision.state is not None:
            self._publish_status(decision.state, goal.seq, decision.status, decision.message)
