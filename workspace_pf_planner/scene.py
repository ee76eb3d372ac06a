# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Read scene files and write plan results, exactly as ``docs/SCENE_FORMAT.md`` defines them."""

from dataclasses import dataclass
import math
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .collision.attached import attach, AttachedObject
from .exceptions import InputError, PlannerError
from .collision.shapes import Obstacle, OBSTACLE_KINDS
from .model.transforms import pose_matrix
from .planning.pose_goal import PoseGoal
from .planning.result import PlanResult, Status
from .resources import load_yaml_file, resolve_uri
from .model.robot_model import RobotModel

_SCENE_KEYS = {'version', 'robot', 'joints', 'start', 'goal', 'goal_pose', 'fixed',
               'obstacles', 'attached'}
_GOAL_POSE_KEYS = {'link', 'position', 'orientation', 'position_tolerance',
                   'orientation_tolerance'}
_OBSTACLE_KEYS = {'name', 'type', 'size', 'radius', 'length', 'file', 'scale', 'position',
                  'orientation'}
# Tolerance for a mimic joint's value in ``fixed`` to agree with its master's (SCENE_FORMAT.md).
_MIMIC_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Scene:
    """A planning problem as read from a scene file."""

    path: str
    urdf_path: Optional[str]
    package_paths: Tuple[str, ...]
    srdf_path: Optional[str]
    joints: Optional[Tuple[str, ...]]
    start: Dict[str, float]
    goal: Dict[str, float]
    fixed: Dict[str, float]
    obstacles: Tuple[Obstacle, ...]
    goal_pose: Optional[PoseGoal] = None  # in place of ``goal`` (then empty)
    attached: Tuple[AttachedObject, ...] = ()  # held objects, posed in their links' frames


@dataclass(frozen=True)
class Problem:
    """A scene resolved against its robot: the model and the start and goal vectors."""

    model: RobotModel
    start: np.ndarray
    goal: Optional[np.ndarray]  # None with a pose goal
    obstacles: Tuple[Obstacle, ...]
    warnings: Tuple[str, ...]
    srdf_text: Optional[str] = None
    goal_pose: Optional[PoseGoal] = None


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            float(value)):
        raise InputError(f'{where} must be a finite number, got {value!r}')
    return float(value)


def _numbers(value: Any, count: int, where: str) -> List[float]:
    if not isinstance(value, (list, tuple)) or len(value) != count:
        raise InputError(f'{where} must be a list of {count} numbers, got {value!r}')
    return [_number(v, where) for v in value]


def _joint_map(value: Any, where: str) -> Dict[str, float]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise InputError(f'{where} must map joint names to positions, got {value!r}')
    return {str(name): _number(position, f'{where}.{name}') for name, position in value.items()}


def _obstacle(entry: Any, index: int, base_dir: str,
              package_paths: Sequence[str]) -> Obstacle:
    where = f'obstacles[{index}]'
    if not isinstance(entry, dict):
        raise InputError(f'{where} must be a mapping, got {entry!r}')
    name = entry.get('name')
    if not isinstance(name, str) or not name:
        raise InputError(f'{where} needs a non-empty name')
    where = f'obstacle {name!r}'
    unknown = sorted(set(entry) - _OBSTACLE_KEYS)
    if unknown:
        raise InputError(f'{where}: unknown keys {unknown}')
    kind = entry.get('type')
    if kind not in OBSTACLE_KINDS:
        raise InputError(f'{where}: unknown type {kind!r} (use one of {list(OBSTACLE_KINDS)})')
    if 'position' not in entry:
        raise InputError(f'{where}: position is missing')
    position = _numbers(entry['position'], 3, f'{where}.position')
    orientation = _numbers(entry.get('orientation', [0, 0, 0, 1]), 4, f'{where}.orientation')
    T = pose_matrix(position, orientation)
    if kind == 'box':
        return Obstacle(name, kind, T, size=tuple(_numbers(entry.get('size'), 3,
                                                           f'{where}.size')))
    if kind == 'sphere':
        return Obstacle(name, kind, T, radius=_number(entry.get('radius'), f'{where}.radius'))
    if kind == 'cylinder':
        return Obstacle(name, kind, T, radius=_number(entry.get('radius'), f'{where}.radius'),
                        length=_number(entry.get('length'), f'{where}.length'))
    file = entry.get('file')
    if not isinstance(file, str) or not file:
        raise InputError(f'{where}: a mesh obstacle needs a file')
    scale = entry.get('scale', [1.0, 1.0, 1.0])
    return Obstacle(name, kind, T, mesh_path=resolve_uri(file, package_paths, base_dir),
                    mesh_scale=tuple(_numbers(scale, 3, f'{where}.scale')))


def _attached(entry: Any, index: int, base_dir: str,
              package_paths: Sequence[str]) -> AttachedObject:
    """Return an ``attached:`` entry: an obstacle entry with ``link`` and ``touch_links``."""
    if not isinstance(entry, dict):
        raise InputError(f'attached[{index}] must be a mapping, got {entry!r}')
    link = entry.get('link')
    where = f'attached object {entry.get("name")!r}'
    if not isinstance(link, str) or not link:
        raise InputError(f'{where} needs the link that holds it')
    touch = entry.get('touch_links')
    if touch is not None and (not isinstance(touch, list) or
                              not all(isinstance(n, str) for n in touch)):
        raise InputError(f'{where}: touch_links must be a list of link names')
    shape = {k: v for k, v in entry.items() if k not in ('link', 'touch_links')}
    return AttachedObject(_obstacle(shape, index, base_dir, package_paths), link,
                          None if touch is None else tuple(touch))


def load_scene(path: str) -> Scene:
    """Read and check a scene file.

    Raises:
        InputError: unreadable YAML, unknown keys or types, non-finite numbers, bad sizes.
    """
    document = load_yaml_file(path, 'scene file')
    if not isinstance(document, dict):
        raise InputError(f'scene file {path!r} must hold a mapping')
    unknown = sorted(set(document) - _SCENE_KEYS)
    if unknown:
        raise InputError(f'scene file {path!r}: unknown keys {unknown}')
    if document.get('version', 1) != 1:
        raise InputError(f'scene file {path!r}: unsupported version {document.get("version")!r}'
                         f' (this planner reads version 1)')
    base_dir = os.path.dirname(os.path.abspath(path))
    robot = document.get('robot') or {}
    if not isinstance(robot, dict):
        raise InputError('robot must be a mapping with urdf and package_paths')
    package_paths = robot.get('package_paths') or []
    if not isinstance(package_paths, list) or not all(isinstance(p, str) for p in package_paths):
        raise InputError('robot.package_paths must be a list of directories')
    package_paths = tuple(p if os.path.isabs(p) else os.path.join(base_dir, p)
                          for p in package_paths)
    urdf = robot.get('urdf')
    if urdf is not None and not isinstance(urdf, str):
        raise InputError('robot.urdf must be a path')
    urdf_path = None if urdf is None else (urdf if os.path.isabs(urdf) else
                                           os.path.join(base_dir, urdf))
    srdf = robot.get('srdf')
    if srdf is not None and not isinstance(srdf, str):
        raise InputError('robot.srdf must be a path')
    srdf_path = None if srdf is None else (srdf if os.path.isabs(srdf) else
                                           os.path.join(base_dir, srdf))
    joints = document.get('joints')
    if joints is not None and (not isinstance(joints, list) or not all(
            isinstance(j, str) for j in joints)):
        raise InputError('joints must be a list of joint names')
    if 'start' not in document:
        raise InputError(f'scene file {path!r}: start is missing')
    if ('goal' in document) == ('goal_pose' in document):
        raise InputError(f'scene file {path!r}: give either goal (joint values) or goal_pose '
                         f'(the tool\'s pose), not ' + ('both' if 'goal' in document else
                                                        'neither'))
    goal_pose = _goal_pose(document['goal_pose']) if 'goal_pose' in document else None
    obstacles_entry = document.get('obstacles') or []
    if not isinstance(obstacles_entry, list):
        raise InputError('obstacles must be a list')
    obstacles = tuple(_obstacle(entry, i, base_dir, package_paths)
                      for i, entry in enumerate(obstacles_entry))
    attached_entry = document.get('attached') or []
    if not isinstance(attached_entry, list):
        raise InputError('attached must be a list')
    attached = tuple(_attached(entry, i, base_dir, package_paths)
                     for i, entry in enumerate(attached_entry))
    return Scene(os.path.abspath(path), urdf_path, package_paths, srdf_path,
                 None if joints is None else tuple(joints),
                 _joint_map(document['start'], 'start'),
                 _joint_map(document.get('goal'), 'goal'),
                 _joint_map(document.get('fixed'), 'fixed'), obstacles, goal_pose, attached)


def _goal_pose(entry: Any) -> PoseGoal:
    """Return the scene's ``goal_pose`` (docs/SCENE_FORMAT.md)."""
    if not isinstance(entry, dict):
        raise InputError('goal_pose must be a mapping with position and orientation')
    unknown = sorted(set(entry) - _GOAL_POSE_KEYS)
    if unknown:
        raise InputError(f'goal_pose: unknown keys {unknown}')
    if 'position' not in entry:
        raise InputError('goal_pose.position is missing')
    link = entry.get('link')
    if link is not None and not isinstance(link, str):
        raise InputError('goal_pose.link must be a link name')
    optional = {key: _number(entry[key], f'goal_pose.{key}')
                for key in ('position_tolerance', 'orientation_tolerance') if key in entry}
    return PoseGoal(tuple(_numbers(entry['position'], 3, 'goal_pose.position')),
                    tuple(_numbers(entry.get('orientation', [0.0, 0.0, 0.0, 1.0]), 4,
                                   'goal_pose.orientation')), link, **optional)


def resolve_problem(scene: Scene, model: RobotModel,
                    planned_joints: Optional[Sequence[str]] = None) -> Problem:
    """Apply a scene's joints, start, goal and fixed values to a robot model.

    Args:
        scene: the scene.
        model: the robot, any planned joints (they are chosen again here).
        planned_joints: joints to plan when the scene does not list them.

    Raises:
        InputError: unknown joints, missing goal or start values, a mimic joint fixed at a
            value that disagrees with its master.
    """
    planned = scene.joints if scene.joints else planned_joints
    variables = set(model.variable_names)
    for label, mapping in (('start', scene.start), ('goal', scene.goal),
                           ('fixed', scene.fixed)):
        unknown = sorted(set(mapping) - variables)
        if unknown:
            raise InputError(f'{label} names unknown joints {unknown}; the robot\'s movable '
                             f'joints are {list(model.variable_names)}')
    model = model.with_joints(planned, {})
    warnings = []
    held = {}
    for name in model.variable_names:
        if name in model.joint_names or name in model.mimic:
            continue
        if name in scene.fixed:
            held[name] = scene.fixed[name]
        elif name in scene.start:
            held[name] = scene.start[name]
    for name in sorted(set(scene.fixed) & set(model.joint_names)):
        raise InputError(f'joint {name!r} is both planned and fixed; remove it from one')
    model = model.with_joints(model.joint_names, held)
    values = model.variable_values(np.zeros(model.dof))
    for name, value in scene.fixed.items():
        if name in model.mimic:
            master = model.mimic[name][0]
            if master in model.joint_names:
                raise InputError(f'mimic joint {name!r} follows planned joint {master!r}: it '
                                 f'cannot be fixed')
            if abs(values[name] - value) > _MIMIC_TOLERANCE:
                raise InputError(f'fixed mimic joint {name!r} = {value} disagrees with its '
                                 f'master {master!r} (which gives {values[name]})')
    lower = dict(zip(model.variable_names, model.variable_limits()[0]))
    upper = dict(zip(model.variable_names, model.variable_limits()[1]))
    for name, value in held.items():
        if not lower[name] <= value <= upper[name]:
            warnings.append(f'held joint {name!r} = {value} is outside its limits '
                            f'[{lower[name]}, {upper[name]}]; taken as given')
    missing_goal = [n for n in model.joint_names if n not in scene.goal]
    if missing_goal and scene.goal_pose is None:
        raise InputError(f'goal has no value for planned joints {missing_goal}')
    missing_start = [n for n in model.joint_names if n not in scene.start]
    if missing_start:
        raise InputError(f'start has no value for planned joints {missing_start}')
    start = np.array([scene.start[n] for n in model.joint_names])
    goal = None if scene.goal_pose is not None else \
        np.array([scene.goal[n] for n in model.joint_names])
    srdf_text = None
    if scene.srdf_path:
        try:
            with open(scene.srdf_path, 'r', encoding='utf-8') as stream:
                srdf_text = stream.read()
        except OSError as error:
            raise InputError(f'cannot read SRDF {scene.srdf_path!r}: {error}') from error
    if scene.attached:
        model = attach(model, scene.attached)
    return Problem(model, start, goal, scene.obstacles, tuple(warnings), srdf_text,
                   scene.goal_pose)


def result_to_dict(result: PlanResult) -> Dict[str, Any]:
    """Return the plan result document of docs/SCENE_FORMAT.md (plus its optional keys)."""
    document = {
        'status': result.status,
        'message': result.message,
        'joint_names': list(result.joint_names),
        'path': np.asarray(result.path).tolist(),
        'iterations': int(result.iterations),
        'planning_time': float(result.planning_time),
        'min_clearance': _json_number(result.min_clearance),
    }
    if result.trajectory is not None:
        document['trajectory'] = {
            'time_from_start': result.trajectory.times.tolist(),
            'positions': result.trajectory.positions.tolist(),
            'velocities': result.trajectory.velocities.tolist(),
            'accelerations': result.trajectory.accelerations.tolist(),
        }
        document['path_length'] = float(result.path_length)
        document['duration'] = result.trajectory.duration
    if math.isfinite(result.goal_position_error):
        document['goal_position_error'] = float(result.goal_position_error)
        document['goal_orientation_error'] = float(result.goal_orientation_error)
    return document


def input_error_result(error: PlannerError, joint_names: Sequence[str] = ()) -> Dict[str, Any]:
    """Return the plan result document for input that could not be planned at all."""
    return {'status': Status.INVALID_INPUT, 'message': str(error),
            'joint_names': list(joint_names), 'path': [], 'iterations': 0,
            'planning_time': 0.0, 'min_clearance': None}


def _json_number(value: float) -> Optional[float]:
    """Return a JSON number, or None for inf and NaN (no obstacle gives a null clearance)."""
    return float(value) if math.isfinite(value) else None
