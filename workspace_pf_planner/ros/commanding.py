# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""What the node commands the controller, and how it follows the arm (a mixin of the node).

``Commanding`` holds the node's side of execution: where a plan starts (braking a moving arm
first), stops, the re-check thread that brakes and replans when obstacles block the rest of
the motion, and the execution monitor fed by the joint states. The decisions are
``workspace_pf_planner.supervisor``'s; this is their wiring.
"""

import time
from typing import Optional

import numpy as np

from ..execution.interpolation import KinematicState
from ..model.robot_model import RobotModel
from ..planning.result import Status
from ..supervisor import execution, goals
from ..supervisor.goal_state import GoalState
from ..supervisor.recheck import (checked_against, decide, first_look, obstacles_fingerprint,
                                  unchecked, Verdict)
from . import conversions as conv


class Commanding:
    """The brakes, the re-check thread and the execution monitoring of ``PlannerNode``."""

    def _now(self) -> float:
        """Return the node's clock [s]: the clock of every commanded motion and joint state."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _plan_start(self, seq: int, model: RobotModel, limits, snapshot: np.ndarray
                    ) -> np.ndarray:
        """Return where a plan starts (``execution.plan_start``), sending its stop first.

        The stop of a moving arm goes out before the plan is made; the plan's trajectory
        is then published behind the brake's rest.
        """
        decided = []

        def decide(motion, brake, now):
            with self._lock:
                following = (self._execution is not None or self._brake is not None) and \
                    self._commanded_joints == tuple(model.joint_names)
                speeds = [self._velocities.get(n) for n in model.joint_names]
                positions = [self._positions.get(n) for n in model.joint_names]
            measured = None if any(x is None for x in speeds + positions) else \
                KinematicState(np.array(positions), np.array(speeds), np.zeros(len(speeds)))
            decided.append(execution.plan_start(
                motion, brake, following, snapshot, measured, limits, now,
                (model.lower_limits, model.upper_limits)))
            return decided[-1].brake

        self._publish_brake(decide, model, superseding=seq)
        return decided[-1].positions

    def _publish_brake(self, make, model: RobotModel, superseding: Optional[int] = None
                       ) -> Optional[execution.Brake]:
        """Publish the stop ``make`` computes, computed again until it goes out in time.

        A stop computed for a moment the arm has since left (the thread was kept from
        publishing it) starts from a state the controller no longer has: it is computed
        again, from the command as it then stands.

        Args:
            make: ``make(commanded, brake, now)``, the stop of the command at ``now`` or None.
            model: the robot model, for the message.
            superseding: the new goal the stop is for; the execution it ends is pre-empted.

        Returns:
            The stop published, or None when ``make`` found none.
        """
        for attempt in range(execution.PUBLISH_ATTEMPTS):
            with self._lock:
                motion, seen = self._commanded, self._brake
            began = self._now()
            moment = began + self._brake_lead  # when it will go out
            brake = make(motion, seen, moment)
            if brake is None:
                return None
            msg = conv.trajectory_to_msg(brake.stop.trajectory, model.joint_names,
                                         self._stamp(), model.root_link)
            self._brake_lead = execution.next_lead(self._brake_lead, self._now() - began)
            early = moment - self._now()
            if early > 0.0:
                time.sleep(early)
            with self._lock:
                if self._commanded is not motion or self._brake is not seen:
                    continue  # another thread commanded meanwhile: stop what runs now
                if not execution.on_time(moment, self._now()) and \
                        attempt + 1 < execution.PUBLISH_ATTEMPTS:
                    continue
                previous = self._execution
                self._commanded, self._brake = brake.motion, brake
                self._commanded_joints = tuple(model.joint_names)
                self._published = self._execution = None
                # Under the lock: no other thread commands between the check and the message.
                self._trajectory_pub.publish(msg)
            break
        else:
            return None
        if previous is not None and superseding is not None and previous.seq != superseding:
            self._publish_status(GoalState.PREEMPTED, previous.seq, Status.PREEMPTED,
                                 f'execution stopped along its motion for goal {superseding}')
        return brake

    def _stamp(self):
        """Return the header stamp of a trajectory: 0 (start on receipt) or the node's clock."""
        if self._execution_settings.stamp_on_node_clock:
            return self.get_clock().now().to_msg()
        return None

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
            obstacles, _ = self._store.snapshot(time.monotonic(), self._resolver())
            fingerprint = obstacles_fingerprint(obstacles)
        now = self._now()
        verdict = first_look(published, fingerprint, now)
        if verdict is Verdict.FINISHED:
            with self._lock:  # Done: the trajectory has nothing left to check.
                if self._published is published:
                    self._published = None
            return
        if verdict is Verdict.UNCHANGED:
            self._remainder.prepare(published.model)  # before any change must be checked
            return
        new = unchecked(published, obstacles)
        warn = self.get_logger().warning
        free = not new or self._remainder.check(published, new, now, warn)
        goal = published.goal
        with self._lock:
            if self._published is not published:
                return  # A newer trajectory was published meanwhile.
            stale = self._latest_accepted != goal.seq or self._pending is not None
            # A replan needs a fresh state to start from, as a new goal does.
            refusal = None if free or stale else self._refusal()
            decision = decide(published, free, stale, refusal, now)
            if decision.verdict is Verdict.CLEAR:
                self._published = checked_against(published, obstacles, fingerprint)
                return
            self._published = None
        if decision.verdict in (Verdict.REPLAN, Verdict.STOP):
            # The brake goes out before anything else: the arm must not drive on while the
            # replan runs.
            model = published.model
            limits = execution.joint_limits(model, goal.params)
            # Only the motion found blocked is stopped: one commanded since is another's.
            self._publish_brake(lambda motion, _, now: execution.brake(
                motion, limits, now, (model.lower_limits, model.upper_limits))
                if motion is published.motion else None, model)
        if decision.verdict is Verdict.REPLAN and not self._replan(goal, obstacles):
            with self._lock:
                reason = goals.moot_reason(goal, self._closing, self._latest_accepted,
                                           self._description_version)
            self._publish_status(GoalState.PREEMPTED, goal.seq, Status.PREEMPTED,
                                 f'goal {goal.seq}: the obstacles changed and now collide with '
                                 f'the rest of its trajectory; braked to rest along its motion '
                                 f'and not planned again: {reason}')
            return
        if decision.state is not None:
            self._publish_status(decision.state, goal.seq, decision.status, decision.message)

    def _replan(self, goal, obstacles) -> bool:
        """Queue ``goal`` to be planned again from the state now; False when it is moot.

        A goal accepted while the brake went out is waiting or being planned: it stands, and
        is not replaced by this one.
        """
        with self._lock:
            if self._moot(goal):
                return False
            self._pending = goal._replace(state=dict(self._positions),
                                          obstacles=tuple(obstacles), replan=True)
            self._lock.notify_all()
            return True

    # --- execution monitoring -----------------------------------------------------------

    def _follow_execution(self, positions, velocities, when: float) -> None:
        """Feed one joint state to the execution monitor; say when its state changes.

        An aborted execution is braked from the measured state (the arm does not follow
        the command, so the command is no guide), as a trajectory controller would hold.

        Args:
            positions: joint positions by name.
            velocities: joint velocities by name (may lack joints).
            when: the state's time on the node's clock [s].
        """
        with self._lock:
            following = self._execution
            if following is None:
                return
            news = following.update(when, positions, velocities)
            if news is not None and news.done and self._execution is following:
                self._execution = None
            model, params = self._published_model, self._params
            if news is not None and news.state == GoalState.ABORTED:
                self._published = self._brake = self._commanded = None
        if news is None:
            return
        self._say(following.seq, goals.execution(following.seq, news))
        if news.state == GoalState.ABORTED:
            self.get_logger().warning(f'goal {following.seq}: execution aborted: {news.reason}')
            limits = execution.joint_limits(model, params)
            self._publish_brake(lambda motion, seen, now: execution.brake_measured(
                following.last_state, limits, now, (model.lower_limits, model.upper_limits),
                measured_at=when), model)
