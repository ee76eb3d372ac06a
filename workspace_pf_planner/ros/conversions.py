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
from ..model.transforms import pose_matrix
from ..execution.interpolation import PointTrajectory
from ..supervisor.goal_state import GoalState

# Upper bound that keeps one joint state from exhausting the node [count].
MAX_JOINTS = 1000

# Diagnostic levels per goal state.
LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, \
    DiagnosticStatus.ERROR
_OK_STATES = (GoalState.ACCEPTED, GoalState.PLANNING, GoalState.REACHED,
              GoalState.EXECUTING, GoalState.SUCCEEDED)
_WARN_STATES = (GoalState.FAILED, GoalState.PREEMPTED, GoalState.BLOCKED,
                GoalState.REPLANNING, GoalState.STOPPED)
# Every other state (aborted) is an error.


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


def joint_state_velocities(msg) -> Dict[str, float]:
    """Return a JointState's finite velocities by name (empty when it has none per name)."""
    if len(msg.velocity) != len(msg.name):
        return {}
    return {n: float(v) for n, v in zip(msg.name, msg.velocity) if math.isfinite(v)}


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

def trajectory_to_msg(trajectory: PointTrajectory, joint_names: Sequence[str],
                      stamp: Optional[TimeMsg] = None, frame_id: str = '') -> JointTrajectory:
    """Return the trajectory_msgs/JointTrajectory of a point trajectory.

    Positions, and velocities and accelerations where the trajectory has them (a
    joint_trajectory_controller then interpolates cubics or quintics). ``stamp`` None is
    stamp 0: the controller starts the trajectory when it receives it.

    Raises:
        InputError: no points, or times that are not strictly increasing after rounding to
            nanoseconds.
    """
    if len(trajectory.times) < 1:
        raise InputError('a trajectory needs at least one point')
    msg = JointTrajectory()
    msg.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    msg.joint_names = list(joint_names)
    previous = -1
    for k, t in enumerate(trajectory.times):
        duration = seconds_to_duration(t)
        nanoseconds = duration.sec * 1_000_000_000 + duration.nanosec
        if nanoseconds <= previous:
            raise InputError('trajectory times are not strictly increasing')
        previous = nanoseconds
        point = JointTrajectoryPoint(positions=[float(x) for x in trajectory.positions[k]],
                                     time_from_start=duration)
        if trajectory.velocities is not None:
            point.velocities = [float(x) for x in trajectory.velocities[k]]
        if trajectory.accelerations is not None:
            point.accelerations = [float(x) for x in trajectory.accelerations[k]]
        msg.points.append(point)
    return msg


def msg_to_trajectory(msg: JointTrajectory) -> PointTrajectory:
    """Return the point trajectory of a JointTrajectory (fields every point carries).

    Raises:
        InputError: no points, or points of different sizes.
    """
    if not msg.points:
        raise InputError('the trajectory has no points')
    n = len(msg.joint_names)

    def field(name):
        rows = [list(getattr(p, name)) for p in msg.points]
        if not all(len(r) == n for r in rows):
            return None
        return np.array(rows, dtype=float).reshape(len(rows), n)
    positions = field('positions')
    if positions is None:
        raise InputError('every point needs one position per joint')
    velocities = field('velocities')
    accelerations = field('accelerations') if velocities is not None else None
    times = np.array([duration_to_seconds(p.time_from_start) for p in msg.points])
    return PointTrajectory(times, positions, velocities, accelerations)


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
