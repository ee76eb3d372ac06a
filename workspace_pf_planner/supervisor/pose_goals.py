# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's pose and named goals, converted and checked without rclpy.

A pose goal (``~/pose_goal``) is the tool's pose in a frame: the planning frame, or any link
of the robot (taken at the current joint state); one beyond the arm's reach is refused before
it is admitted, so that it neither pre-empts nor brakes the goal the arm follows. A named goal
(``~/named_goal``) is a ``group_state`` of the SRDF; an unknown name is refused with the known
ones.
"""

from typing import Callable, Dict, Mapping, Optional, Sequence
from xml.etree import ElementTree

import numpy as np

from ..exceptions import InputError
from ..planning.pose_goal import matrix_quaternion, PoseGoal, quaternion_matrix, reach_bound


def parse_group_states(text: str) -> Dict[str, Dict[str, float]]:
    """Return the SRDF's ``group_state`` elements: name → joint positions by name.

    Raises:
        InputError: the SRDF is not XML, or a joint value is not a number.
    """
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise InputError(f'cannot parse the SRDF: {error}') from error
    states: Dict[str, Dict[str, float]] = {}
    for element in root.iter('group_state'):
        name = element.get('name')
        if not name:
            continue
        positions = states.setdefault(name, {})
        for joint in element.iter('joint'):
            try:
                positions[joint.get('name')] = float(joint.get('value'))
            except (TypeError, ValueError) as error:
                raise InputError(f'SRDF group_state {name!r}: joint {joint.get("name")!r} has '
                                 f'no numeric value') from error
    return states


def group_states_or_none(text: str) -> Dict[str, Dict[str, float]]:
    """Return ``parse_group_states`` of the SRDF, or no states when it cannot be parsed.

    The node reports an unparsable SRDF once, where it takes its disabled pairs.
    """
    try:
        return parse_group_states(text)
    except InputError:
        return {}


def named_goal_positions(states: Dict[str, Dict[str, float]], name: str,
                         planned_joints: Sequence[str]) -> Dict[str, float]:
    """Return the planned joints' positions of the named state.

    Joints of the state that are not planned (fingers) are left out.

    Raises:
        InputError: an unknown name (the message lists the known ones), or a state that
            lacks a planned joint.
    """
    if name not in states:
        known = ', '.join(sorted(states)) or 'none: no SRDF with group_state elements'
        raise InputError(f'unknown named goal {name!r}; known: {known}')
    state = states[name]
    missing = [joint for joint in planned_joints if joint not in state]
    if missing:
        raise InputError(f'named goal {name!r} gives no value for planned joints {missing}')
    return {joint: state[joint] for joint in planned_joints}


def planning_model(model, planned_joints: Sequence[str], positions: Mapping[str, float]):
    """Return the robot as a plan from this state sees it (``geometry_cache``'s rule).

    Its planned joints (empty: the model's), the other joints held where the state gives
    them, at the model's defaults where it does not (a gripper nobody reports).
    """
    planned = list(planned_joints) or list(model.joint_names)
    held = {n: positions[n] for n in model.variable_names
            if n not in planned and n not in model.mimic and n in positions}
    return model.with_joints(planned, held)


def frames_at(model, positions: Mapping[str, float]) -> Callable[[str], Optional[np.ndarray]]:
    """Return T_planning_frame (4, 4) of a frame name at the state (the planning frame or a link).

    Only the model's planned joints must have positions; None when one lacks it.
    """
    root = model.root_link

    def resolve(frame: str) -> Optional[np.ndarray]:
        if frame == root:
            return np.eye(4)
        if frame not in model.link_names:
            raise InputError(f'frame {frame!r} is neither the planning frame {root!r} nor a '
                             f'link of robot {model.name!r}')
        if any(n not in positions for n in model.joint_names):
            return None
        q = np.array([positions[n] for n in model.joint_names])
        return model.link_pose_array(q)[model.link_index(frame)]
    return resolve


def pose_goal_in_planning_frame(
        frame: str, position: Sequence[float], orientation: Sequence[float],
        resolve: Callable[[str], Optional[np.ndarray]], link: Optional[str],
        position_tolerance: float, orientation_tolerance: float) -> PoseGoal:
    """Return a pose given in ``frame`` as a PoseGoal in the planning frame.

    Args:
        frame: the pose's frame; empty: the planning frame.
        position: (3,) [m] in that frame.
        orientation: quaternion (x, y, z, w) in that frame.
        resolve: T_planning_frame (4, 4) of a frame name (``frames_at``),
            None while the joint state is unknown; raises InputError for an unknown frame.
        link: the tool link, or None: the planner's.
        position_tolerance: [m].
        orientation_tolerance: [rad]; π: position only.

    Raises:
        InputError: an unknown frame, a link frame before a joint state, a malformed pose.
    """
    local = PoseGoal(tuple(position), tuple(orientation), link, position_tolerance,
                     orientation_tolerance)
    T_frame = np.eye(4) if not frame else resolve(frame)
    if T_frame is None:
        raise InputError(f'pose goal frame {frame!r} is a robot link, but no joint state '
                         f'gives its pose yet')
    T_pose = np.eye(4)
    T_pose[:3, :3] = quaternion_matrix(local.orientation)
    T_pose[:3, 3] = local.position
    T = T_frame @ T_pose
    return PoseGoal(tuple(T[:3, 3]), tuple(matrix_quaternion(T[:3, :3])), link,
                    position_tolerance, orientation_tolerance)


def reach_problem(model, positions: Mapping[str, float], goal: PoseGoal,
                  default_link: Optional[str]) -> Optional[str]:
    """Return why a pose is beyond the arm's reach, or None.

    The bound is the planner's (``pose_goal.reach_bound``) on the node's robot at the
    current joint state. None also when it cannot be told here (no tool link known, a joint
    state lacking a joint): the planner then tests it itself.

    Args:
        model: the robot as the plan sees it (``planning_model``).
        positions: the current joint positions by name.
        goal: the pose goal, in the planning frame.
        default_link: the tool when the goal names none (the last attractive link), or None.
    """
    link = goal.link or default_link
    if link is None or link not in model.link_names:
        return None
    try:
        centre, radius = reach_bound(model, link, np.array([positions[n]
                                                           for n in model.joint_names]))
    except (InputError, KeyError):
        return None
    distance = float(np.linalg.norm(np.asarray(goal.position) - centre))
    if distance <= radius + goal.position_tolerance:
        return None
    return (f'the pose is outside the arm\'s reach: {link} at '
            f'{[round(v, 4) for v in goal.position]} is {distance:.3f} m from the first joint '
            f'that moves it, which reaches at most {radius:.3f} m')
