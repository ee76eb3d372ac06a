# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node's ROS parameters: declared with descriptors, validated as a set, read as settings.

The core's parameters (``params.PARAMETERS``) and the node's own (``NODE_PARAMETERS``) are
declared alike; a change is refused unless the whole set stays valid (the on-set callback
only validates, the post-set callback applies).
"""

from typing import Any, Dict, List, NamedTuple, Optional, Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import ParameterType, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..exceptions import PlannerError
from ..params import PARAMETERS, ParameterSpec, PlannerParameters
from ..supervisor.execution import ExecutionSettings
from ..perception.pointcloud import MAX_POINTS
from ..perception.scene_inputs import check_frames, PerceptionSettings
from .mesh_policy import MAX_MESH_FILE_SIZE, MAX_TRIANGLES, MeshLimits

# Parameters of the node itself, declared beside the core ones in the same form.
NODE_PARAMETERS: Dict[str, ParameterSpec] = {
    'robot_description': ParameterSpec(
        str, '', 'URDF XML used when nothing is published on the robot_description topic '
        '(before urdf_path)', read_only=True),
    'robot_description_semantic': ParameterSpec(
        str, '', 'SRDF XML used when nothing is published on the robot_description_semantic '
        'topic (before srdf_path): its disable_collisions link pairs are never checked',
        read_only=True),
    'srdf_path': ParameterSpec(
        str, '', 'SRDF file used when no robot_description_semantic is published or set',
        read_only=True),
    'package_paths': ParameterSpec(
        tuple, (), 'directories searched for package:// URIs of robot and marker meshes '
        '(after the ament index); applies to the next robot description and marker',
        element=str),
    'joint_state_timeout': ParameterSpec(
        float, 1.0, 'a goal is refused when the newest joint state is older than this and '
        'none arrives within this; 0 disables the check [s]', 0.0, 3600.0),
    'publish_markers': ParameterSpec(bool, True, 'publish ~/markers after every plan'),
    'mesh_max_file_size': ParameterSpec(
        int, MAX_MESH_FILE_SIZE, 'largest MESH_RESOURCE file a marker may name [bytes]',
        1, 2 ** 31 - 1),
    'mesh_max_triangles': ParameterSpec(
        int, MAX_TRIANGLES, 'most triangles of a MESH_RESOURCE or TRIANGLE_LIST marker',
        1, 10_000_000),
    'mesh_allowed_directories': ParameterSpec(
        tuple, (), 'directories MESH_RESOURCE files must lie below (symbolic links resolved); '
        'empty: file:// meshes are refused and package:// ones come only from the ament '
        'index and package_paths', element=str),
    'trajectory_stamp': ParameterSpec(
        str, 'zero', 'header.stamp of published trajectories: zero (the controller starts them '
        'on receipt, whatever its clock) or node_clock (the node\'s time of publication; only '
        'for a controller on the same clock)'),
    'path_tolerance': ParameterSpec(
        float, 0.1, 'largest deviation of a joint state from the commanded trajectory while '
        'it runs; beyond it the execution is aborted and the arm braked [rad or m]',
        1e-6, 100.0),
    'execution_goal_tolerance': ParameterSpec(
        float, 0.01, 'largest distance of every joint from the last point for the execution '
        'to succeed [rad or m]', 1e-6, 100.0),
    'goal_time_tolerance': ParameterSpec(
        float, 2.0, 'time after the trajectory\'s end within which the arm must be at rest '
        'within execution_goal_tolerance, else the execution is aborted; 0: no limit [s]',
        0.0, 3600.0),
    'stopped_velocity_tolerance': ParameterSpec(
        float, 0.01, 'the arm is at rest when every joint is slower than this [rad/s or m/s]',
        1e-6, 100.0),
    'recheck_interval': ParameterSpec(
        float, 0.05, 'shortest time between two re-checks of the executing trajectory '
        'against changed obstacles; 0 disables the re-check [s]', 0.0, 60.0),
    'tool_link': ParameterSpec(
        str, '', 'the link whose pose ~/pose_goal gives; empty: the link of the last '
        'attractive point'),
    'pose_position_tolerance': ParameterSpec(
        float, 1e-3, 'distance from a pose goal\'s position within which it is reached [m]',
        1e-6, 1.0),
    'pose_orientation_tolerance': ParameterSpec(
        float, 0.01, 'angle of the rotation from a pose goal\'s orientation within which it is '
        'reached; pi: the position only [rad]', 1e-6, 3.14159265358979),
    'pointcloud_voxel_size': ParameterSpec(
        float, 0.02, 'edge of the cells a point cloud is filtered to; each occupied cell is '
        'an obstacle (merged into boxes) [m]', 0.002, 1.0),
    'pointcloud_self_filter_padding': ParameterSpec(
        float, 0.02, 'points within this of the robot\'s links (at the newest joint state) '
        'are taken for the robot itself and dropped [m]', 0.0, 1.0),
    'pointcloud_align_grid': ParameterSpec(
        bool, True, 'turn the point clouds\' voxel grid about z to line up with the first '
        'cloud\'s walls, and shift it to put its largest planes mid-cell: turned walls then '
        'merge into few boxes; false: pointcloud_grid_yaw'),
    'pointcloud_grid_yaw': ParameterSpec(
        float, 0.0, 'the voxel grid\'s turn about the planning frame\'s z when '
        'pointcloud_align_grid is false [rad]', -3.14159265358979, 3.14159265358979),
    'pointcloud_persistence': ParameterSpec(
        float, 0.0, 'a point cloud older than this is dropped (the camera stopped); 0: kept '
        'until the next one [s]', 0.0, 3600.0),
    'pointcloud_max_points': ParameterSpec(
        int, 2_000_000, 'point clouds announcing more points (height x width) are refused',
        1, MAX_POINTS),
    'pointcloud_marker_interval': ParameterSpec(
        float, 1.0, 'shortest time between two ~/markers of the filtered cloud; 0: none [s]',
        0.0, 3600.0),
    'world_frame': ParameterSpec(
        str, '', 'a frame above the planning frame (world, map) that markers and clouds may '
        'come in; empty: none'),
    'world_to_planning_frame': ParameterSpec(
        tuple, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0), 'the planning frame\'s pose in world_frame, '
        'x y z qx qy qz qw [m]', element=float),
    'static_frames': ParameterSpec(
        tuple, (), 'frames markers and clouds may come in, each "child parent x y z qx qy qz '
        'qw": the child\'s pose in the parent (the planning frame, world_frame, a robot link '
        'or another static frame), as one static transform each', element=str),
    'attach_touch_links': ParameterSpec(
        tuple, (), 'links a held object (attached_objects) may touch besides its own; empty: '
        'every link below the holding link (a gripper\'s fingers)', element=str),
}

_TYPES = {float: ParameterType.PARAMETER_DOUBLE, int: ParameterType.PARAMETER_INTEGER,
          bool: ParameterType.PARAMETER_BOOL, str: ParameterType.PARAMETER_STRING}
_ARRAY_TYPES = {float: Parameter.Type.DOUBLE_ARRAY, str: Parameter.Type.STRING_ARRAY}
# Parameters that name directories: every entry must be a non-empty string.
_DIRECTORY_LISTS = ('package_paths', 'mesh_allowed_directories')


def parameter_descriptor(name: str, spec: ParameterSpec) -> ParameterDescriptor:
    """Return the ROS descriptor of one parameter: type, description, range, read-only."""
    descriptor = ParameterDescriptor(name=name, description=spec.description,
                                     read_only=spec.read_only)
    if spec.kind is tuple:
        descriptor.type = _ARRAY_TYPES[spec.element].value
        return descriptor
    descriptor.type = _TYPES[spec.kind]
    if spec.kind is float and spec.minimum is not None:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(spec.minimum), to_value=float(spec.maximum), step=0.0)]
    elif spec.kind is int and spec.minimum is not None:
        descriptor.integer_range = [IntegerRange(
            from_value=int(spec.minimum), to_value=int(spec.maximum), step=1)]
    return descriptor


def parameter_value(parameter: Parameter) -> Any:
    """Return a parameter's value in the form PlannerParameters takes (lists as tuples)."""
    value = parameter.value
    if isinstance(value, (list, tuple)) or hasattr(value, 'tolist'):
        return tuple(value)
    return value


def declare_parameters(node: Node) -> None:
    """Declare the core's and the node's parameters on ``node``, with their descriptors."""
    for name, spec in list(PARAMETERS.items()) + list(NODE_PARAMETERS.items()):
        descriptor = parameter_descriptor(name, spec)
        if spec.kind is tuple:
            array_type = _ARRAY_TYPES[spec.element]
            # ROS cannot infer an empty list's type: declare typed, then give the default.
            declared = node.declare_parameter(name, array_type, descriptor)
            if declared.type_ == Parameter.Type.NOT_SET:
                node.set_parameters([Parameter(name, array_type, list(spec.default))])
        else:
            node.declare_parameter(name, spec.default, descriptor)


def read_planner_parameters(node: Node) -> PlannerParameters:
    """Return the core's parameters as ``node`` holds them now."""
    return PlannerParameters.from_mapping(
        {name: parameter_value(node.get_parameter(name)) for name in PARAMETERS})


class NodeSettings(NamedTuple):
    """The node's own parameters that may change while it runs."""

    package_paths: Tuple[str, ...]
    state_timeout: float  # [s]; 0: any joint state is fresh
    publish_markers: bool
    recheck_interval: float  # [s]; 0: no re-check
    mesh_limits: MeshLimits


STAMP_CHOICES = ('zero', 'node_clock')


def read_execution_settings(node: Node) -> ExecutionSettings:
    """Return the execution parameters as ``node`` holds them now."""
    def value(name):
        return node.get_parameter(name).value
    return ExecutionSettings(
        float(value('path_tolerance')), float(value('execution_goal_tolerance')),
        float(value('goal_time_tolerance')), float(value('stopped_velocity_tolerance')),
        value('trajectory_stamp') == 'node_clock')


def read_settings(node: Node) -> NodeSettings:
    """Return the node's own settings as ``node`` holds them now."""
    def value(name):
        return node.get_parameter(name).value
    return NodeSettings(
        tuple(value('package_paths')), float(value('joint_state_timeout')),
        bool(value('publish_markers')), float(value('recheck_interval')),
        MeshLimits(int(value('mesh_max_file_size')), int(value('mesh_max_triangles')),
                   tuple(value('mesh_allowed_directories'))))


def read_perception_settings(node: Node) -> PerceptionSettings:
    """Return the point-cloud, frame and held-object settings as ``node`` holds them now."""
    def value(name):
        return node.get_parameter(name).value
    return PerceptionSettings(
        float(value('pointcloud_voxel_size')), float(value('pointcloud_self_filter_padding')),
        float(value('pointcloud_persistence')), int(value('pointcloud_max_points')),
        float(value('pointcloud_marker_interval')), str(value('world_frame')),
        tuple(float(v) for v in value('world_to_planning_frame')),
        tuple(value('static_frames')), tuple(value('attach_touch_links')),
        align_grid=bool(value('pointcloud_align_grid')),
        grid_yaw=float(value('pointcloud_grid_yaw')))


_FRAME_PARAMETERS = ('world_frame', 'world_to_planning_frame', 'static_frames')


def validate(current: PlannerParameters, parameters: List[Parameter],
             frames: Optional[Dict[str, Any]] = None) -> SetParametersResult:
    """Refuse a change that does not form a valid parameter set with ``current``.

    Args:
        current: the planner parameters now.
        parameters: the change.
        frames: the frame parameters now (``world_frame``, ``world_to_planning_frame``,
            ``static_frames``); None: their defaults.
    """
    values: Dict[str, Any] = current.to_dict()
    frame_values = {name: NODE_PARAMETERS[name].default for name in _FRAME_PARAMETERS}
    frame_values.update(frames or {})
    changed_frames = False
    for parameter in parameters:
        if parameter.name in _FRAME_PARAMETERS:
            frame_values[parameter.name] = parameter_value(parameter)
            changed_frames = True
        if parameter.name in PARAMETERS:
            values[parameter.name] = parameter_value(parameter)
        elif parameter.name == 'trajectory_stamp' and parameter.value not in STAMP_CHOICES:
            return SetParametersResult(
                successful=False, reason=f'trajectory_stamp must be one of {STAMP_CHOICES}, '
                f'got {parameter.value!r}')
        elif parameter.name in _DIRECTORY_LISTS:
            paths = parameter_value(parameter)
            if not all(isinstance(p, str) and p for p in paths):
                return SetParametersResult(
                    successful=False, reason=f'{parameter.name} must be directories')
    if changed_frames:
        reason = check_frames(frame_values['world_frame'],
                              frame_values['world_to_planning_frame'],
                              frame_values['static_frames'])
        if reason is not None:
            return SetParametersResult(successful=False, reason=reason)
    try:
        PlannerParameters.from_mapping(values)
    except PlannerError as error:
        return SetParametersResult(successful=False, reason=str(error))
    return SetParametersResult(successful=True)
