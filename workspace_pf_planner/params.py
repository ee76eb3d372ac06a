# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The one planner parameter set: frozen, validated, readable from ROS parameter YAML.

``PARAMETERS`` describes every parameter once (type, default, range, unit, whether it can
change live). The node declares its ROS parameters from it, the offline command reads the same
YAML files, and ``PlannerParameters`` validates whatever comes in.
"""

from dataclasses import dataclass, fields
import math
from typing import Any, Dict, Mapping, NamedTuple, Optional, Tuple

import numpy as np

from .exceptions import ParameterError
from .resources import load_yaml_file


class ParameterSpec(NamedTuple):
    """One planner parameter: its type, default, range and meaning."""

    kind: type  # float, int, bool, str, or tuple for lists (element type in ``element``)
    default: Any
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    element: Optional[type] = None  # list element type
    read_only: bool = False  # cannot change while the node runs


_F, _I, _B, _S, _L = float, int, bool, str, tuple
PARAMETERS: Dict[str, ParameterSpec] = {
    'planned_joints': ParameterSpec(
        _L, (), 'joints to plan; empty: every actuated, non-mimic joint', element=str),
    'attractive_gain': ParameterSpec(
        _F, 1.0, 'ζ: default attractive gain of every attractive control point', 0.0, 1e6),
    'attractive_links': ParameterSpec(
        _L, (), 'links of the attractive control points; empty: the child links of the '
        'planned joints and the tool frames fixed to the last of them', element=str),
    'attractive_offsets': ParameterSpec(
        _L, (), 'attractive points in their link frames, 3 numbers per link [m]; empty: '
        'the link origins', element=float),
    'attractive_gains': ParameterSpec(
        _L, (), 'ζ_i per attractive point; empty: attractive_gain for all', element=float),
    'switch_distance': ParameterSpec(
        _F, 0.1, 'd: distance to the goal where the attraction turns from conic to '
        'quadratic [m]', 1e-6, 100.0),
    'repulsive_gain': ParameterSpec(
        _F, 1e-4, 'η: repulsive gain of every repulsive point', 0.0, 1e6),
    'influence_distance': ParameterSpec(
        _F, 0.05, 'ρ0: default distance of influence of obstacles [m]', 1e-6, 10.0),
    'influence_override_names': ParameterSpec(
        _L, (), 'obstacles whose ρ0 differs from the default', element=str),
    'influence_override_distances': ParameterSpec(
        _L, (), 'ρ0 of each obstacle in influence_override_names [m]', element=float),
    'repulsive_links': ParameterSpec(
        _L, (), 'links of fixed repulsive control points (beyond the floating ones)',
        element=str),
    'repulsive_offsets': ParameterSpec(
        _L, (), 'fixed repulsive points in their link frames, 3 numbers per link [m]; '
        'empty: the link origins', element=float),
    'floating_repulsive': ParameterSpec(
        _B, True, 'repel the point of each link nearest to each obstacle in influence'),
    'self_collision': ParameterSpec(
        _B, True, 'check and repel link-link contacts', read_only=True),
    'step_size': ParameterSpec(
        _F, 0.02, 'α: largest joint change of one descent step [rad or m]', 1e-6, 1.0),
    'goal_tolerance': ParameterSpec(
        _F, 0.01, 'ε: distance in joint space at which the goal counts as reached [rad]',
        1e-9, 1.0),
    'max_iterations': ParameterSpec(
        _I, 5000, 'descent iteration limit of one plan', 1, 10_000_000),
    'time_limit': ParameterSpec(
        _F, 2.0, 'planning time budget of one plan [s]', 1e-3, 3600.0),
    'joint_attraction_gain': ParameterSpec(
        _F, 0.0, 'gain of a joint-space pull toward the goal configuration, added to the '
        'workspace attraction [1/rad² per unit of ζ m²]', 0.0, 1e6),
    'metric_damping': ParameterSpec(
        _F, 1e-3, 'λ: damping of the descent metric Σ ζ JᵀJ + λ I; 0 with '
        'use_metric=false gives the textbook step', 0.0, 1e3),
    'use_metric': ParameterSpec(
        _B, True, 'precondition τ by the attractive points\' metric so that wrist and '
        'shoulder joints move alike (false: the textbook normalized step)'),
    'try_direct_motion': ParameterSpec(
        _B, True, 'before descending, check the straight joint-space motion to the goal as '
        'the shortcut would (convex hulls, shortcut_clearance) and take it when free: the '
        'path the descent and shortcut would return, without the descent'),
    'goal_connect_distance': ParameterSpec(
        _F, 0.5, 'joint-space distance from the goal below which a checked straight move '
        'to the goal is tried [rad]', 0.0, 100.0),
    'goal_influence_scaling': ParameterSpec(
        _B, True, 'shrink ρ0 (and η) of obstacles whose influence reaches the robot at its '
        'goal, as the textbook advises'),
    'escape_local_minima': ParameterSpec(
        _B, True, 'on a stall, escape with random walks and a bidirectional tree of '
        'descents until the time limit'),
    'goal_retreat_distance': ParameterSpec(
        _F, 0.3, 'the escape tree also grows from the goal (and the start) by moving the tool '
        '(the link of the last attractive point) straight back along its z axis, keeping '
        'its orientation, up to this far [m]: the way a gripper left a shelf; where that is '
        'blocked sooner, by lifting the tool this far and drawing it back toward the base '
        '1.5 times as far; 0 disables both',
        0.0, 2.0),
    'stall_window': ParameterSpec(
        _I, 30, 'iterations over which progress is measured to detect a stall', 2, 100000),
    'collision_resolution': ParameterSpec(
        _F, 0.005, 'robot-point motion between checked configurations where the links\' '
        'convex hulls touch (elsewhere verification steps follow the free distance), and '
        'the floor of the search checks\' 3 cm resolution [m]', 1e-5, 1.0),
    'shortcut_iterations': ParameterSpec(
        _I, 100, 'random shortcut attempts on a found path', 0, 100000),
    'shortcut_clearance': ParameterSpec(
        _F, 0.005, 'distance that shortcut moves keep from obstacles (convex hulls) [m]; the '
        'descent\'s own moves keep what the repulsion gives', 0.0, 1.0),
    'velocity_scaling': ParameterSpec(
        _F, 1.0, 'fraction of the URDF velocity limits used by the trajectory', 1e-3, 1.0),
    'acceleration_limit': ParameterSpec(
        _F, 2.0, 'joint acceleration limit of the trajectory [rad/s² or m/s²]', 1e-3, 1e4),
    'acceleration_limits': ParameterSpec(
        _L, (), 'per-joint acceleration limits of the trajectory, one per planned joint; '
        'empty: acceleration_limit for all [rad/s² or m/s²]', element=float),
    'jerk_limit': ParameterSpec(
        _F, 50.0, 'joint jerk limit of the trajectory [rad/s³ or m/s³]', 1e-3, 1e6),
    'jerk_limits': ParameterSpec(
        _L, (), 'per-joint jerk limits, one per planned joint; empty: jerk_limit for all '
        '[rad/s³ or m/s³]', element=float),
    'blend_deviation': ParameterSpec(
        _F, 0.1, 'largest joint-space distance of the blend at a path corner from the planned '
        'path; every blend is verified as executed and shrinks where it fails; 0: the arm '
        'stops at every corner [rad or m]', 0.0, 10.0),
    'trajectory_sample_time': ParameterSpec(
        _F, 0.05, 'time between published trajectory points [s]', 1e-3, 10.0),
    'random_seed': ParameterSpec(
        _I, 0, 'seed of random walks and sampling; equal seeds give equal plans',
        0, 2 ** 31 - 1),
    'urdf_path': ParameterSpec(
        _S, '', 'URDF file used when no robot_description is published or set',
        read_only=True),
}


@dataclass(frozen=True)
class PlannerParameters:
    """Validated planner parameters; see ``PARAMETERS`` for meaning, unit and range."""

    planned_joints: Tuple[str, ...] = PARAMETERS['planned_joints'].default
    attractive_gain: float = PARAMETERS['attractive_gain'].default
    attractive_links: Tuple[str, ...] = ()
    attractive_offsets: Tuple[float, ...] = ()
    attractive_gains: Tuple[float, ...] = ()
    switch_distance: float = PARAMETERS['switch_distance'].default
    repulsive_gain: float = PARAMETERS['repulsive_gain'].default
    influence_distance: float = PARAMETERS['influence_distance'].default
    influence_override_names: Tuple[str, ...] = ()
    influence_override_distances: Tuple[float, ...] = ()
    repulsive_links: Tuple[str, ...] = ()
    repulsive_offsets: Tuple[float, ...] = ()
    floating_repulsive: bool = True
    self_collision: bool = True
    step_size: float = PARAMETERS['step_size'].default
    goal_tolerance: float = PARAMETERS['goal_tolerance'].default
    max_iterations: int = PARAMETERS['max_iterations'].default
    time_limit: float = PARAMETERS['time_limit'].default
    joint_attraction_gain: float = PARAMETERS['joint_attraction_gain'].default
    metric_damping: float = PARAMETERS['metric_damping'].default
    use_metric: bool = True
    try_direct_motion: bool = True
    goal_connect_distance: float = PARAMETERS['goal_connect_distance'].default
    goal_influence_scaling: bool = True
    escape_local_minima: bool = True
    goal_retreat_distance: float = PARAMETERS['goal_retreat_distance'].default
    stall_window: int = PARAMETERS['stall_window'].default
    collision_resolution: float = PARAMETERS['collision_resolution'].default
    shortcut_iterations: int = PARAMETERS['shortcut_iterations'].default
    shortcut_clearance: float = PARAMETERS['shortcut_clearance'].default
    velocity_scaling: float = PARAMETERS['velocity_scaling'].default
    acceleration_limit: float = PARAMETERS['acceleration_limit'].default
    acceleration_limits: Tuple[float, ...] = ()
    jerk_limit: float = PARAMETERS['jerk_limit'].default
    jerk_limits: Tuple[float, ...] = ()
    blend_deviation: float = PARAMETERS['blend_deviation'].default
    trajectory_sample_time: float = PARAMETERS['trajectory_sample_time'].default
    random_seed: int = PARAMETERS['random_seed'].default
    urdf_path: str = ''

    def __post_init__(self):
        """Coerce each value to its declared type and check its range and shape."""
        for f in fields(self):
            spec = PARAMETERS[f.name]
            object.__setattr__(self, f.name, _coerce(f.name, spec, getattr(self, f.name)))
        for links, offsets in (('attractive_links', 'attractive_offsets'),
                               ('repulsive_links', 'repulsive_offsets')):
            n, m = len(getattr(self, links)), len(getattr(self, offsets))
            if m not in (0, 3 * n):
                raise ParameterError(f'{offsets} needs 3 numbers per entry of {links} '
                                     f'({3 * n}), or none; got {m}')
        if self.attractive_gains and len(self.attractive_gains) != len(self.attractive_links):
            raise ParameterError(
                f'attractive_gains needs one gain per attractive link '
                f'({len(self.attractive_links)}), or none; got {len(self.attractive_gains)}')
        if any(g < 0 for g in self.attractive_gains):
            raise ParameterError('attractive_gains must not be negative')
        if len(self.influence_override_names) != len(self.influence_override_distances):
            raise ParameterError('influence_override_names and influence_override_distances '
                                 'must have the same length')
        if any(not d > 0 for d in self.influence_override_distances):
            raise ParameterError('influence_override_distances must be positive')
        for name in ('acceleration_limits', 'jerk_limits'):
            if any(not (v > 0 and math.isfinite(v)) for v in getattr(self, name)):
                raise ParameterError(f'{name} must be finite and positive, one per planned '
                                     f'joint (or empty)')

    def replace(self, **changes) -> 'PlannerParameters':
        """A copy with some parameters changed (validated again)."""
        values = self.to_dict()
        unknown = sorted(set(changes) - set(values))
        if unknown:
            raise ParameterError(f'unknown parameters {unknown}; known: {sorted(values)}')
        values.update(changes)
        return PlannerParameters(**values)

    def to_dict(self) -> Dict[str, Any]:
        """Parameter name to value (lists as tuples)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], ignore_unknown: bool = False
                     ) -> 'PlannerParameters':
        """Validate a name-to-value mapping; unknown names are an error unless ignored."""
        if not isinstance(values, Mapping):
            raise ParameterError(f'parameters must be a mapping, got {type(values).__name__}')
        unknown = sorted(set(values) - set(PARAMETERS))
        if unknown and not ignore_unknown:
            raise ParameterError(f'unknown parameters {unknown}; known: {sorted(PARAMETERS)}')
        return cls(**{k: v for k, v in values.items() if k in PARAMETERS})

    @classmethod
    def from_yaml(cls, path: str, node_name: Optional[str] = None) -> 'PlannerParameters':
        """Read a ROS 2 parameter file (``/**:`` or ``<node>:`` then ``ros__parameters:``).

        A plain mapping of parameter names is accepted too.
        """
        document = load_yaml_file(path, 'parameter file', ParameterError)
        return cls.from_mapping(ros_parameters_section(document, node_name, path))


def ros_parameters_section(document: Any, node_name: Optional[str], origin: str) -> dict:
    """The ``ros__parameters`` mapping of a ROS 2 parameter document (or the plain mapping)."""
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ParameterError(f'{origin}: a parameter file must hold a mapping')
    sections = []
    for key, value in document.items():
        if isinstance(value, dict) and 'ros__parameters' in value:
            name = str(key).lstrip('/')
            if key in ('/**', '**') or node_name is None or name.split('/')[-1] == node_name:
                sections.append(value['ros__parameters'] or {})
    if not sections:
        if any(isinstance(v, dict) and 'ros__parameters' in v for v in document.values()):
            return {}
        return document
    merged: dict = {}
    for section in sections:
        if not isinstance(section, dict):
            raise ParameterError(f'{origin}: ros__parameters must be a mapping')
        merged.update(section)
    return merged


def _coerce(name: str, spec: ParameterSpec, value: Any) -> Any:
    if spec.kind is tuple:
        if isinstance(value, (str, bytes)) or not hasattr(value, '__iter__'):
            raise ParameterError(f'{name} must be a list, got {value!r}')
        items = tuple(value)
        if spec.element is float:
            out = []
            for item in items:
                if isinstance(item, bool) or not isinstance(
                        item, (int, float, np.integer, np.floating)) or not math.isfinite(item):
                    raise ParameterError(f'{name} must hold finite numbers, got {item!r}')
                out.append(float(item))
            return tuple(out)
        if not all(isinstance(item, str) and item for item in items):
            raise ParameterError(f'{name} must hold non-empty strings, got {list(items)}')
        return items
    if spec.kind is bool:
        if not isinstance(value, (bool, np.bool_)):
            raise ParameterError(f'{name} must be true or false, got {value!r}')
        return bool(value)
    if spec.kind is str:
        if not isinstance(value, str):
            raise ParameterError(f'{name} must be a string, got {value!r}')
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f'{name} must be a number, got {value!r}')
    if spec.kind is int:
        if float(value) != int(value):
            raise ParameterError(f'{name} must be a whole number, got {value!r}')
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f'{name} must be finite, got {value!r}')
    if spec.minimum is not None and value < spec.minimum or \
            spec.maximum is not None and value > spec.maximum:
        raise ParameterError(f'{name} = {value} is outside [{spec.minimum}, {spec.maximum}]: '
                             f'{spec.description}')
    return value
