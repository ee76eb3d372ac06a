# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Pose goals and named goals taken from their topics (a mixin of the node).

``PoseGoalIntake`` converts ``~/pose_goal`` (PoseStamped) and ``~/named_goal`` (an SRDF
group_state's name) into goals, with ``workspace_pf_planner.supervisor.pose_goals`` deciding
what they mean; admission and pre-emption are the joint goal's.
"""

from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from ..exceptions import InputError
from ..supervisor import pose_goals


class PoseGoalIntake:
    """The pose and named goal callbacks of ``PlannerNode``."""

    def _on_named_goal(self, msg: String) -> None:
        """Plan to an SRDF group_state: its planned joints' positions as a joint goal."""
        with self._lock:
            states, model = self._group_states, self._model
            planned = self._params.planned_joints
        try:
            if model is None:
                raise InputError('no robot model yet: a named goal needs its joints')
            positions = pose_goals.named_goal_positions(states, msg.data,
                                                        planned or model.joint_names)
        except InputError as error:
            with self._lock:
                self._goal_seq += 1
                seq = self._goal_seq
            self._reject(seq, 'invalid_input', str(error))
            return
        self._on_goal(JointState(name=list(positions), position=list(positions.values())))

    def _on_pose_goal(self, msg: PoseStamped) -> None:
        """Plan to a pose of the tool (supervisor.pose_goals), as ``_on_goal`` does.

        Its frame and reach are taken on the robot as the plan will see it: the planned
        joints at the current state, the others held (a gripper no one reports does not
        make a link frame unknown).
        """
        self._await_fresh_state()
        with self._lock:
            self._goal_seq += 1
            seq = self._goal_seq
            # Without a robot or a state no frame resolves: say that, as for a joint goal.
            refusal = self._refusal()
            model, positions = self._model, dict(self._positions)
            planned, links = self._params.planned_joints, self._params.attractive_links
        if refusal is not None:
            self._reject(seq, *refusal)
            return
        p, o = msg.pose.position, msg.pose.orientation
        try:
            model = pose_goals.planning_model(model, planned, positions)
            pose = pose_goals.pose_goal_in_planning_frame(
                msg.header.frame_id, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w),
                pose_goals.frames_at(model, positions),
                self.get_parameter('tool_link').value or None,
                self.get_parameter('pose_position_tolerance').value,
                self.get_parameter('pose_orientation_tolerance').value)
        except InputError as error:
            self._reject(seq, 'invalid_input', str(error))
            return
        problem = pose_goals.reach_problem(model, positions, pose, links[-1] if links else None)
        if problem is not None:
            self._reject(seq, 'goal_unreachable', problem)
            return
        self._admit(seq, {}, pose)
