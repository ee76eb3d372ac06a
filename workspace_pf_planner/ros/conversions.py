# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""ROS messages to and from the planner's core types: times, joint states, poses, results.

Plain Python over message objects: no node, no executor, so it is tested without
``rclpy.init``.
"""

import math
from typing import Dict, Mapping, Optional, Sequence

from builtin_interfaces.msg import Duration as DurationMsg
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose
import numpy as np
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ..exceptions import InputError
from ..geometry import pose_matrix
from ..supervisor.goal_state import GoalState

# Upper bound that keeps one joint state from exhausting the node [count].
MAX_JOINTS = 1000

# Diagnostic levels per goal state.
LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, \
    DiagnosticStatus.ERROR
_OK_STATES = (GoalState.ACCEPTED, GoalState.PLANNING, GoalState.REACHED)
_WARN_STATES = (GoalState.FAILED, GoalState.PREEMPTED, GoalState.BLOCKED,
                GoalState.REPLANNING, GoalState.STOPPED)


# --- time -------------------------------------------------------------------------------

def duration_to_seconds(duration: DurationMsg) -> float:
    """Return the seconds of a builtin_interfaces Duration."""
    return float(duration.sec) + 1e-9 * float(duration.nanosec)


def seconds_to_duration(seconds: float) -> DurationMsg:
    """Return a builtin_interfaces Duration of ``seconds`` (>= 0), to the nanosecond."""
    total = int(round(float(seconds) * 1e9))
    if total < 0:
        raise InputError(f'a duration must not be negative, got {seconds} s')
    return DurationMsg(sec=total // 1_000_000_000, nanosec=total % 1_000_000_000)


# --- joint states and goals ---------------------------------------------------------------

def joint_state_positions(msg, what: str = 'joint state') -> Dict[str, float]:
    """Named positions of a sensor_msgs/JointState.

    Raises:
        InputError: names and positions of different lengths, more than ``MAX_JOINTS``
            names, an empty or repeated name, or a non-finite position.
    """
    names, positions = list(msg.name), list(msg.position)
    if len(names) > MAX_JOINTS:
        raise InputError(f'{what} names {len(names)} joints; at most {MAX_JOINTS} are accepted')
    if len(names) != len(positions):
        raise InputError(f'{what} has {len(names)} names but {len(positions)} positions')
    if any(not isinstance(n, str) or not n for n in names):
        raise InputError(f'{what} has an empty joint name')
    if len(set(names)) != len(names):
        repeated = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f'{what} names joints more than once: {repeated}')
    bad = [n for n, p in zip(names, positions) if not math.isfinite(p)]
    if bad:
        raise InputError(f'{what} has non-finite positions for {bad}')
    return {n: float(p) for n, p in zip(names, positions)}


def merge_joint_state(current: Mapping[str, float], msg) -> Dict[str, float]:
    """Return the current named positions updated by a (possibly partial) JointState message.

    The whole message is refused when any part of it is invalid; ``current`` is not changed.
    """
    merged = dict(current)
    merged.update(joint_state_positions(msg))
    return merged


def goal_configuration(positions: Mapping[str, float], joint_names: Sequence[str],
                       movable_names: Sequence[str] = ()) -> np.ndarray:
    """Return the planned-joint vector of a goal given as named positions.

    Args:
        positions: goal positions by name (from ``joint_state_positions``).
        joint_names: the planned joints, in order.
        movable_names: every movable joint of the robot (for a clearer message).

    Raises:
        InputError: a name that is not a planned joint, or a planned joint without a value.
    """
    unknown = [n for n in positions if n not in joint_names]
    if unknown:
        held = [n for n in unknown if n in movable_names]
        detail = f' ({held} are joints of the robot that are not planned)' if held else ''
        raise InputError(f'goal names unknown joints {unknown}{detail}; planned joints are '
                         f'{list(joint_names)}')
    missing = [n for n in joint_names if n not in positions]
    if missing:
        raise InputError(f'goal has no position for planned joints {missing}')
    return np.array([positions[n] for n in joint_names], dtype=float)


# --- poses -------------------------------------------------------------------------------

def pose_to_matrix(pose: Pose) -> np.ndarray:
    """Return T (4, 4) of a geometry_msgs/Pose; an all-zero quaternion counts as identity.

    RViz treats the zero quaternion (the message default) as identity, and so do we.

    Raises:
        InputError: non-finite numbers.
    """
    q = pose.orientation
    quat = (q.x, q.y, q.z, q.w)
    if all(c == 0.0 for c in quat):
        quat = (0.0, 0.0, 0.0, 1.0)
    p = pose.position
    return pose_matrix((p.x, p.y, p.z), quat)


def matrix_to_pose(T: np.ndarray) -> Pose:
    """Return the geometry_msgs/Pose of T (4, 4) (the inverse of ``pose_to_matrix``)."""
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in T[:3, 3])
    R = T[:3, :3]
    # Shepperd's method on the largest diagonal term, for a well-conditioned quaternion.
    trace = np.trace(R)
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        w, x, y, z = 0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, \
            (R[1, 0] - R[0, 1]) / s
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 1e-12))
        q = np.zeros(3)
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        w = (R[k, j] - R[j, k]) / s
        x, y, z = q
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = \
        float(x), float(y), float(z), float(w)
    return pose


# --- results to messages ----------------------------------------------------------------

def trajectory_to_msg(result, stamp: Optional[TimeMsg] = None, frame_id: str = ''
                      ) -> JointTrajectory:
    """Return a trajectory_msgs/JointTrajectory of a reached PlanResult.

    Raises:
        InputError: the result did not reach its goal, has no trajectory, or its times are
            not strictly increasing after rounding to nanoseconds.
    """
    trajectory = result.trajectory
    if not result.reached or trajectory is None or len(trajectory.times) < 1:
        raise InputError(f'only a reached plan has a trajectory (status {result.status!r})')
    msg = JointTrajectory()
    msg.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    msg.joint_names = list(result.joint_names)
    previous = -1
    for t, q, v in zip(trajectory.times, trajectory.positions, trajectory.velocities):
        duration = seconds_to_duration(t)
        nanoseconds = duration.sec * 1_000_000_000 + duration.nanosec
        if nanoseconds <= previous:
            raise InputError('trajectory times are not strictly increasing')
        previous = nanoseconds
        msg.points.append(JointTrajectoryPoint(
            positions=[float(x) for x in q], velocities=[float(x) for x in v],
            time_from_start=duration))
    return msg


def hold_trajectory_msg(joint_names: Sequence[str], positions: np.ndarray,
                        stamp: Optional[TimeMsg] = None, frame_id: str = '') -> JointTrajectory:
    """Return a one-point JointTrajectory that holds ``positions`` (n,) at rest: a stop."""
    msg = JointTrajectory()
    msg.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    msg.joint_names = list(joint_names)
    msg.points = [JointTrajectoryPoint(positions=[float(x) for x in positions],
                                       velocities=[0.0] * len(joint_names),
                                       time_from_start=DurationMsg())]
    return msg


def stop_trajectory_msg(joint_names: Sequence[str], stamp: Optional[TimeMsg] = None,
                        frame_id: str = '') -> JointTrajectory:
    """Return an empty JointTrajectory: controllers cancel what they run and hold position."""
    msg = JointTrajectory()
    msg.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    msg.joint_names = list(joint_names)
    return msg


def status_to_msg(state: str, goal_id: int, *, name: str, hardware_id: str,
                  status: str = '', message: str = '', result=None,
                  extra: Optional[Mapping[str, str]] = None) -> DiagnosticStatus:
    """Return the ``~/status`` message of one step of one goal.

    Args:
        state: ``accepted``, ``planning``, ``reached``, ``failed``, ``rejected`` or
            ``preempted``.
        goal_id: the goal's sequence number (counted by the node from 1).
        name: the node's fully qualified name.
        hardware_id: the robot's name.
        status: the planner's status word (``reached``, ``local_minimum``, ...).
        message: what happened, in words.
        result: the PlanResult, when there is one: adds iterations, planning time, clearance.
        extra: more key-value pairs.
    """
    if state in _OK_STATES:
        level = LEVEL_OK
    elif state in _WARN_STATES:
        level = LEVEL_WARN
    else:
        level = LEVEL_ERROR
    values = {'state': str(state), 'goal_id': str(goal_id), 'status': status or state}
    if result is not None:
        values['iterations'] = str(int(result.iterations))
        values['planning_time'] = f'{result.planning_time:.6f}'
        values['min_clearance'] = f'{result.min_clearance:.6f}' \
            if math.isfinite(result.min_clearance) else 'inf'
        if result.trajectory is not None:
            values['duration'] = f'{result.trajectory.duration:.6f}'
            values['points'] = str(len(result.trajectory.times))
    values.update(extra or {})
    return DiagnosticStatus(level=level, name=name, message=message or str(state),
                            hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])


def status_values(msg: DiagnosticStatus) -> Dict[str, str]:
    """Return the key-value pairs of a DiagnosticStatus as a dict."""
    return {kv.key: kv.value for kv in msg.values}
