# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's planning thread: descriptions, geometry, goals, and publishing what it plans.

``GoalRunning`` is the part of ``PlannerNode`` that runs in that thread; it shares the
node's state and lock (see ``node.py``) and asks ``workspace_pf_planner.supervisor`` what to
say and when a geometry serves again. Braking, re-checking and following the execution are
``commanding.Commanding``'s.
"""

import dataclasses
import time
from typing import Optional, Tuple

from ..exceptions import PlannerError
from ..collision.robot_geometry import RobotGeometry
from ..collision.world import CollisionWorld
from ..planning.planner import Planner
from ..planning.result import PlanResult, Status
from ..planning.warmup import load_compiled_kernels
from ..execution.commanded import CommandedMotion
from ..model.robot_model import RobotModel
from ..supervisor import descriptions, execution, goals
from ..supervisor.goal_state import GoalState
from ..supervisor.goals import Goal
from ..supervisor.rate_limited_log import log_cause
from ..supervisor.recheck import checked_against, obstacles_fingerprint, Published
from . import conversions as conv
from .visualization import result_markers

# How often the idle planning thread looks whether the joint state calls for another robot
# geometry (held joints moved, a new model), built then instead of at the next goal [s].
PREPARE_INTERVAL = 0.1
# How often a plan waiting for a brake to end looks whether a newer goal made it moot [s].
REST_WAIT_POLL = 0.05
# The longest a goal waits for the first cloud to be taken [s]: its intake compiles the
# cloud kernels after an install (tens of seconds on a busy machine).
FIRST_CLOUD_WAIT = 60.0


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

        Obstacles in link frames are placed again with that model. A cloud being taken
        while the node has none yet (the first, which compiles the cloud kernels after an
        install) is waited for and joins the goal's obstacles: without it the arm would be
        planned through what the camera already sees.
        """
        with self._lock:
            if self._cloud_intake and self._cloud.layer(time.monotonic()) is None:
                self.get_logger().info(f'goal {goal.seq}: waiting for the first point cloud '
                                       'to be taken')
                version = self._obstacle_version
                self._lock.wait_for(lambda: self._closing or not self._cloud_intake,
                                    timeout=FIRST_CLOUD_WAIT)
                if self._obstacle_version != version and self._model is not None:
                    obstacles, _ = self._store.snapshot(time.monotonic(), self._resolver())
                    goal = goal._replace(obstacles=tuple(obstacles))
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
        self._publish_status(GoalState.PREEMPTED, goal.seq, Status.PREEMPTED, reason, result)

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
            limits = execution.joint_limits(model, goal.params)
            measured = goals.start_configuration(goal, model.joint_names)
            world = CollisionWorld(geometry, goal.obstacles)
            planner = Planner(world, goal.params)
        except PlannerError as error:
            self._reject(goal.seq, 'invalid_input', str(error))
            return
        # A goal no plan can reach fails before it stops a moving arm.
        problem = None if q_goal is None else planner.goal_problem(q_goal)
        if problem is not None:
            result = PlanResult(problem[0], problem[1], model.joint_names, measured[None])
        else:
            start = self._plan_start(goal.seq, model, limits, measured)
            if goal.pose is not None:
                result = planner.plan_pose(start, goal.pose,
                                           should_stop=lambda: self._moot(goal),
                                           measure_clearance=False)
                q_goal = result.path[-1]
            else:
                result = planner.plan(start, q_goal, should_stop=lambda: self._moot(goal),
                                      measure_clearance=False)
        if result.status == Status.PREEMPTED or (not result.reached and self._moot(goal)):
            self._say_moot(goal, result)
            return
        if result.reached:
            self._publish_reached(goal, model, planner, result)
        else:
            self._publish_unreached(goal, result)
        if self._settings.publish_markers:
            self._markers_pub.publish(result_markers(
                world, goal.params, result.path[0], q_goal, result,
                self.get_clock().now().to_msg()))

    def _publish_reached(self, goal: Goal, model: RobotModel, planner: Planner, result) -> None:
        while True:
            now = self._now()
            with self._lock:
                brake, motion = self._brake, self._commanded
            if not execution.continues(result.path[0], brake, motion, now):
                self._plan_again(goal)
                return
            wait = execution.wait_behind(brake, now)
            if wait > 0.0:
                time.sleep(min(wait, REST_WAIT_POLL))
                if self._moot(goal):
                    self._say_moot(goal, result)
                    return
                with self._lock:
                    # The brake was replaced or dropped meanwhile (an aborted execution): the
                    # arm will not rest at the plan's start.
                    replaced = self._brake is not brake or self._commanded is not motion
                if replaced:
                    self._plan_again(goal)
                    return
                continue
            trajectory = result.trajectory
            start = execution.controller_start(motion, result.path[0], now)
            msg = conv.trajectory_to_msg(trajectory, model.joint_names, self._stamp(),
                                         model.root_link)
            commanded = CommandedMotion(trajectory, start, now)
            monitor = execution.monitor(commanded, self._execution_settings)
            with self._lock:
                if self._brake is not brake or self._commanded is not motion:
                    continue  # another thread commanded meanwhile: continue that instead
                previous = self._execution
                self._commanded, self._brake = commanded, None
                self._commanded_joints = tuple(model.joint_names)
                self._published = checked_against(
                    Published(goal, model, commanded, 0), goal.obstacles,
                    obstacles_fingerprint(goal.obstacles))
                self._execution = None  # followed once 'reached' is said, so it comes first
                self._published_model = model
                self._lock.notify_all()
                # Under the lock: no other thread commands between the check and the message.
                self._trajectory_pub.publish(msg)
            break
        if previous is not None and previous.seq != goal.seq:
            self._publish_status(GoalState.PREEMPTED, previous.seq, Status.PREEMPTED,
                                 f'execution pre-empted by goal {goal.seq}')
        # Measured once the trajectory is out: the status reports it, the robot need not
        # wait for it.
        result = dataclasses.replace(result, min_clearance=planner.trajectory_clearance(
            result.trajectory, result.path[0]))
        stamp = msg.header.stamp
        announcement, extra = goals.reached(goal, result, (stamp.sec, stamp.nanosec), now)
        self._say(goal.seq, announcement, result, extra)
        with self._lock:
            if self._commanded is commanded:
                self._execution = execution.Following(goal.seq, model.joint_names, monitor)
        self.get_logger().info(goals.reached_summary(goal, result))

    def _plan_again(self, goal: Goal) -> None:
        """Plan ``goal`` again: its plan starts from a state the arm has left.

        A goal made moot meanwhile (a newer goal waits) is not planned again, and says so:
        its final status is its answer.
        """
        with self._lock:
            moot = self._moot(goal)
            if not moot and self._pending is None:
                self._pending = goal._replace(state=dict(self._positions))
                self._lock.notify_all()
        if moot:
            self._say_moot(goal)
            return
        self.get_logger().warning(
            f'goal {goal.seq}: the arm moved on while it was planned (its plan starts from a '
            'state the arm has left); planning it again')

    def _publish_unreached(self, goal: Goal, result) -> None:
        outcome = goals.unreached(goal, result)
        self._say(goal.seq, outcome.announcement, result)
        self.get_logger().warning(outcome.log)
