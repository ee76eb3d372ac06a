# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planner as an rclpy node: wiring between topics, parameters and the planner core.

Callbacks only convert messages (``ros_conversions``), take a snapshot under one lock and hand
work to one planning thread, which parses robot descriptions, plans and publishes. So joint
states and obstacles keep flowing while a plan runs, a new goal pre-empts the running plan, and
every plan sees one consistent snapshot of robot, state, obstacles and parameters.
docs/NODE.md describes the interface.
"""

import dataclasses
import math
import re
import threading
import time
from typing import Any, Dict, FrozenSet, List, NamedTuple, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import ParameterType, SetParametersResult
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from . import ros_conversions as conv
from .exceptions import InputError, PlannerError
from .geometry import CollisionWorld, Obstacle, parse_srdf_disabled_pairs, RobotGeometry
from .params import PARAMETERS, ParameterSpec, PlannerParameters
from .planner import default_attractive_links, load_compiled_kernels, Planner, PREEMPTED
from .robot_model import RobotModel

NODE_NAME = 'workspace_pf_planner'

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
        float, 1.0, 'a goal is refused when the newest joint state is older than this; '
        '0 disables the check [s]', 0.0, 3600.0),
    'publish_markers': ParameterSpec(bool, True, 'publish ~/markers after every plan'),
    'mesh_max_file_size': ParameterSpec(
        int, conv.MAX_MESH_FILE_SIZE, 'largest MESH_RESOURCE file a marker may name [bytes]',
        1, 2 ** 31 - 1),
    'mesh_max_triangles': ParameterSpec(
        int, conv.MAX_TRIANGLES, 'most triangles of a MESH_RESOURCE or TRIANGLE_LIST marker',
        1, 10_000_000),
    'mesh_allowed_directories': ParameterSpec(
        tuple, (), 'directories MESH_RESOURCE files must lie below (symbolic links resolved); '
        'empty: file:// meshes are refused and package:// ones come only from the ament '
        'index and package_paths', element=str),
    'recheck_interval': ParameterSpec(
        float, 0.05, 'shortest time between two re-checks of the executing trajectory '
        'against changed obstacles; 0 disables the re-check [s]', 0.0, 60.0),
}

_TYPES = {float: ParameterType.PARAMETER_DOUBLE, int: ParameterType.PARAMETER_INTEGER,
          bool: ParameterType.PARAMETER_BOOL, str: ParameterType.PARAMETER_STRING}
_ARRAY_TYPES = {float: Parameter.Type.DOUBLE_ARRAY, str: Parameter.Type.STRING_ARRAY}
# A cause is logged once, then at most once per this interval with a count [s].
LOG_INTERVAL = 10.0
# Held joints whose values change less than this keep the robot geometry [rad or m].
HELD_TOLERANCE = 1e-6
# Held joints within this of the values the self-collision pairs were sampled at keep those
# pairs [rad or m]: a geometry for a gripper's jittering encoder then costs 3 ms, not the
# 110 ms of sampling. The pairs left out touch in every sampled configuration, so a
# millimetre moves their parts rigidly together, it does not part them by the motion.
PAIR_REUSE_TOLERANCE = 1e-3
# How often the idle planning thread looks whether the joint state calls for another robot
# geometry (held joints moved, a new model), built then instead of at the next goal [s].
PREPARE_INTERVAL = 0.1


def parameter_descriptor(name: str, spec: ParameterSpec) -> ParameterDescriptor:
    """The ROS descriptor of one parameter: type, description, range, read-only."""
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
    """A parameter's value in the form PlannerParameters takes (lists as tuples)."""
    value = parameter.value
    if isinstance(value, (list, tuple)) or hasattr(value, 'tolist'):
        return tuple(value)
    return value


class _Goal(NamedTuple):
    """Everything one plan needs, taken at once when the goal arrived."""

    seq: int
    positions: Dict[str, float]  # goal, by name
    state: Dict[str, float]  # joint state, by name
    obstacles: Tuple[Obstacle, ...]  # in the planning frame
    params: PlannerParameters
    model: RobotModel
    model_version: int
    description_version: int  # robot descriptions received when the goal arrived
    replan: bool = False  # re-planned because obstacles now block its trajectory
    disabled_pairs: FrozenSet[Tuple[str, str]] = frozenset()  # the SRDF's, by link name


class _Published(NamedTuple):
    """The trajectory last published, as the re-check needs it."""

    goal: _Goal
    model: RobotModel  # the planning model (planned and held joints)
    times: np.ndarray  # (M,) [s]
    positions: np.ndarray  # (M, n)
    start: float  # time.monotonic() of publication [s]
    fingerprint: int  # of the obstacles it was last checked against


def obstacles_fingerprint(obstacles) -> int:
    """A hash of obstacles' shapes and poses: equal obstacles give equal fingerprints."""
    return hash(tuple((o.name, o.kind, o.T_world_obstacle.tobytes(), tuple(o.size),
                       o.radius, o.length, o.mesh_path, tuple(o.mesh_scale))
                      for o in obstacles))


def remaining_path(times: np.ndarray, positions: np.ndarray, elapsed: float) -> np.ndarray:
    """The configurations (K, n) of a trajectory from time ``elapsed`` [s] to its end.

    The first row is the trajectory interpolated at ``elapsed``; then the later points.
    """
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float).reshape(len(times), -1)
    if elapsed >= times[-1]:
        return positions[-1:].copy()
    elapsed = max(float(elapsed), float(times[0]))
    now = np.array([np.interp(elapsed, times, positions[:, j])
                    for j in range(positions.shape[1])])
    return np.vstack([now[None], positions[times > elapsed]])


class _Description(NamedTuple):
    source: str  # 'topic' | 'parameter' | 'urdf_path'
    text: str  # URDF XML, or the file path for urdf_path
    package_paths: Tuple[str, ...]


class _RateLimitedLog:
    """Log each cause once, then at most once per interval with the number suppressed."""

    def __init__(self, logger, interval: float = LOG_INTERVAL):
        self._logger = logger
        self._interval = interval
        self._seen: Dict[str, Tuple[float, int]] = {}
        self._lock = threading.Lock()

    def __call__(self, level: str, cause: str, message: str) -> None:
        now = time.monotonic()
        with self._lock:
            last, suppressed = self._seen.get(cause, (-math.inf, 0))
            if now - last < self._interval:
                self._seen[cause] = (last, suppressed + 1)
                return
            self._seen[cause] = (now, 0)
        if suppressed:
            message += f' ({suppressed} more like this since the last report)'
        # One call per severity: rclpy refuses a call site whose severity changes
        # ("Logger severity cannot be changed between calls"), and the callback dies.
        if level == 'error':
            self._logger.error(message)
        elif level == 'warning':
            self._logger.warning(message)
        else:
            self._logger.info(message)


class _MessageTaker:
    """Takes one subscription's messages in a thread of its own, in batches while ``busy()``.

    rclpy's executor rebuilds a node's whole wait set in Python for every message it takes
    (subscriptions, parameter services, event handlers), holding the GIL each time, and any
    thread woken per message takes the GIL from the planning thread: joint states at 50 Hz
    made this node's plans 20-40 % slower than the same plans offline. This thread waits on
    the one subscription (as ``rclpy.wait_for_message`` does) and takes every queued message
    in order; while ``busy()`` (a plan runs) it then sleeps ``busy_interval``, so that the
    planning thread is interrupted 10 times a second (the subscription's queue must hold a
    tenth of a second of messages). Otherwise each message is taken as it arrives.
    """

    def __init__(self, node: Node, msg_type, topic: str, qos: QoSProfile, callback, logger,
                 busy, busy_interval: float = 0.1):
        """Subscribe (on ``node``, which no executor spins); ``start`` begins taking."""
        self._node = node
        self._subscription = node.create_subscription(msg_type, topic, callback, qos)
        self._wake = node.create_guard_condition(lambda: None)
        self._callback, self._logger = callback, logger
        self._busy, self._busy_interval = busy, busy_interval
        self._closing = False
        self._thread = threading.Thread(target=self._run, name=f'take {topic}', daemon=True)

    def start(self) -> None:
        """Start the taking thread."""
        self._thread.start()

    def close(self) -> None:
        """Stop the taking thread and wait for it."""
        self._closing = True
        self._wake.trigger()
        self._thread.join(timeout=5.0)

    def _run(self) -> None:
        subscription, context = self._subscription, self._node.context
        wait_set = _rclpy.WaitSet(1, 1, 0, 0, 0, 0, context.handle)
        while not self._closing:
            try:
                with subscription.handle, self._wake.handle, context.handle:
                    wait_set.clear_entities()
                    wait_set.add_subscription(subscription.handle)
                    wait_set.add_guard_condition(self._wake.handle)
                    wait_set.wait(500_000_000)  # 0.5 s: closing is seen even if not woken
                    while not self._closing:
                        taken = subscription.handle.take_message(subscription.msg_type, False)
                        if taken is None:
                            break
                        self._callback(taken[0])
            except Exception as error:  # The thread must outlive any bug; say what broke.
                if self._closing or not context.ok():
                    return
                self._logger.error(f'taking {subscription.topic_name}: '
                                   f'{type(error).__name__}: {error}')
                time.sleep(self._busy_interval)  # a lasting fault must not spin the loop
            if self._busy():
                time.sleep(self._busy_interval)


def _cause(topic: str, message: str) -> str:
    """A rate-limiting key: the message with its numbers and quoted names blanked."""
    return topic + ':' + re.sub(r"'[^']*'|\[[^\]]*\]|[-+.\deE]+", '_', message)[:80]


class PlannerNode(Node):
    """Plans a joint trajectory to each goal, from the latest joint state, around obstacles."""

    def __init__(self, **kwargs):
        """Declare parameters, create topics and start the planning thread.

        Raises:
            ParameterError: the parameters given at start-up do not form a valid set.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._log = _RateLimitedLog(self.get_logger())
        self._lock = threading.Condition()
        self._closing = False
        for name, spec in list(PARAMETERS.items()) + list(NODE_PARAMETERS.items()):
            self._declare(name, spec)
        self._params = self._read_planner_parameters()
        self._package_paths = tuple(self.get_parameter('package_paths').value)
        self._state_timeout = float(self.get_parameter('joint_state_timeout').value)
        self._publish_markers = bool(self.get_parameter('publish_markers').value)
        self._recheck_interval = float(self.get_parameter('recheck_interval').value)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._model: Optional[RobotModel] = None
        self._model_version = 0
        self._model_error = 'no robot description received yet (robot_description topic, ' \
            'robot_description or urdf_path parameter)'
        self._description: Optional[_Description] = None
        self._description_from_topic = False
        self._positions: Dict[str, float] = {}
        self._state_time = -math.inf  # time.monotonic() of the newest joint state [s]
        self._store = conv.ObstacleStore(self._package_paths, limits=self._mesh_limits())
        self._goal_seq = 0
        self._pending: Optional[_Goal] = None
        self._active_seq = 0
        # True while the planning thread handles a description or a goal (under the lock).
        self._working = False
        self._latest_accepted = 0
        self._geometry_key = None
        self._geometry: Optional[RobotGeometry] = None
        # (structure key, held values, link pairs) of the last self-collision sampling.
        self._sampled_pairs: Optional[Tuple[Any, Dict[str, float], Tuple]] = None
        self._unbuildable_key = None  # the last geometry key whose preparation failed
        # Link pairs never checked for self-collision (an SRDF's disable_collisions).
        self._disabled_pairs: FrozenSet[Tuple[str, str]] = frozenset()
        self._description_version = 0
        self._obstacle_version = 0
        self._published: Optional[_Published] = None
        # Received and refused messages, reported in each 'accepted' status [count].
        self._counts = {'joint_states_received': 0, 'joint_states_refused': 0,
                        'obstacle_messages_received': 0, 'markers_refused': 0}

        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                              history=HistoryPolicy.KEEP_LAST)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL,
                             history=HistoryPolicy.KEEP_LAST)
        # Best effort receives from reliable and best-effort joint state publishers alike.
        # Depth 100: while a plan runs they are taken 10 times a second (_MessageTaker),
        # and a 1 kHz publisher then still loses none.
        sensor = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                            history=HistoryPolicy.KEEP_LAST)
        self._trajectory_pub = self.create_publisher(JointTrajectory, 'joint_trajectory',
                                                     reliable)
        self._status_pub = self.create_publisher(DiagnosticStatus, '~/status', reliable)
        self._markers_pub = self.create_publisher(MarkerArray, '~/markers', latched)
        self.create_subscription(String, 'robot_description', self._on_description, latched)
        # MoveIt's move_group publishes the SRDF so, beside the URDF.
        self.create_subscription(String, 'robot_description_semantic', self._on_semantic,
                                 latched)
        # Joint states (50 Hz and more) are taken in a thread of their own (``_MessageTaker``),
        # not by the executor. The topic is resolved by this node, so its remappings apply.
        self._state_node = Node(f'{NODE_NAME}_joint_states', namespace=self.get_namespace(),
                                context=self.context, start_parameter_services=False,
                                use_global_arguments=False)
        self._state_taker = _MessageTaker(self._state_node, JointState,
                                          self.resolve_topic_name('joint_states'), sensor,
                                          self._on_joint_state, self.get_logger(),
                                          busy=lambda: self._working)
        # Raw: a byte-identical repeat of the last array (a scene republished as it is) is
        # recognised without deserializing it, which costs ~30 ms for 500 markers.
        self._last_raw: Dict[str, Tuple[bytes, Tuple]] = {}
        self.create_subscription(MarkerArray, 'obstacles', self._on_raw_markers, reliable,
                                 raw=True)
        self.create_subscription(Marker, 'obstacle', self._on_marker, reliable)
        self.create_subscription(JointState, '~/goal', self._on_goal, reliable)

        self._semantic_from_parameters()
        text = self.get_parameter('robot_description').value
        urdf_path = self._params.urdf_path
        if text:
            self._description = _Description('parameter', text, self._package_paths)
        elif urdf_path:
            self._description = _Description('urdf_path', urdf_path, self._package_paths)
        self._kernel_loader = threading.Thread(target=self._load_kernels, name='kernels',
                                               daemon=True)
        self._kernel_loader.start()
        self._worker = threading.Thread(target=self._work, name='planner', daemon=True)
        self._worker.start()
        # The re-check has its own thread and robot geometry (RobotGeometry is not
        # thread-safe), so it never waits for a plan nor shares the planner's shapes.
        self._monitor_geometry: Tuple[Any, Optional[RobotGeometry]] = (None, None)
        self._monitor = threading.Thread(target=self._watch, name='recheck', daemon=True)
        self._monitor.start()
        self._state_taker.start()
        self.get_logger().info(
            f'ready: goals on {self.resolve_topic_name("~/goal")}, trajectories on '
            f'{self.resolve_topic_name("joint_trajectory")}')

    # --- parameters ---------------------------------------------------------------------

    def _declare(self, name: str, spec: ParameterSpec) -> None:
        descriptor = parameter_descriptor(name, spec)
        if spec.kind is tuple:
            array_type = _ARRAY_TYPES[spec.element]
            # ROS cannot infer an empty list's type: declare typed, then give the default.
            declared = self.declare_parameter(name, array_type, descriptor)
            if declared.type_ == Parameter.Type.NOT_SET:
                self.set_parameters([Parameter(name, array_type, list(spec.default))])
        else:
            self.declare_parameter(name, spec.default, descriptor)

    def _mesh_limits(self) -> conv.MeshLimits:
        return conv.MeshLimits(
            int(self.get_parameter('mesh_max_file_size').value),
            int(self.get_parameter('mesh_max_triangles').value),
            tuple(self.get_parameter('mesh_allowed_directories').value))

    def _read_planner_parameters(self) -> PlannerParameters:
        return PlannerParameters.from_mapping(
            {name: parameter_value(self.get_parameter(name)) for name in PARAMETERS})

    def _validate_parameters(self, parameters: List[Parameter]) -> SetParametersResult:
        """Refuse a change that does not form a valid parameter set; change nothing."""
        with self._lock:
            values = self._params.to_dict()
        for parameter in parameters:
            if parameter.name in PARAMETERS:
                values[parameter.name] = parameter_value(parameter)
            elif parameter.name in ('package_paths', 'mesh_allowed_directories'):
                paths = parameter_value(parameter)
                if not all(isinstance(p, str) and p for p in paths):
                    return SetParametersResult(
                        successful=False, reason=f'{parameter.name} must be directories')
        try:
            PlannerParameters.from_mapping(values)
        except PlannerError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: List[Parameter]) -> None:
        """Take validated changes; the next goal plans with them."""
        params = self._read_planner_parameters()
        with self._lock:
            self._params = params
            self._package_paths = tuple(self.get_parameter('package_paths').value)
            self._store.package_paths = self._package_paths
            self._store.limits = self._mesh_limits()
            self._recheck_interval = float(self.get_parameter('recheck_interval').value)
            self._state_timeout = float(self.get_parameter('joint_state_timeout').value)
            self._publish_markers = bool(self.get_parameter('publish_markers').value)
        self.get_logger().info('parameters changed: ' + ', '.join(
            f'{p.name}={p.value!r}' for p in parameters))

    # --- callbacks (executor thread) ----------------------------------------------------

    def _on_description(self, msg: String) -> None:
        with self._lock:
            self._description = _Description('topic', msg.data, self._package_paths)
            self._description_from_topic = True
            self._description_version += 1  # Abandons the plan in flight.
            self._lock.notify_all()

    def _on_semantic(self, msg: String) -> None:
        self._take_semantic(msg.data, 'the robot_description_semantic topic')

    def _semantic_from_parameters(self) -> None:
        """The robot_description_semantic parameter's SRDF, else srdf_path's file."""
        text = self.get_parameter('robot_description_semantic').value
        path = self.get_parameter('srdf_path').value
        if text:
            self._take_semantic(text, 'the robot_description_semantic parameter')
        elif path:
            try:
                with open(path, 'r', encoding='utf-8') as stream:
                    text = stream.read()
            except OSError as error:
                self._log('error', 'srdf_path', f'cannot read srdf_path {path!r}: {error}; '
                          'every link pair is sampled for self-collision checks instead')
                return
            self._take_semantic(text, f'srdf_path {path!r}')

    def _take_semantic(self, text: str, source: str) -> None:
        """Take an SRDF's disabled link pairs; the next planning geometry leaves them out.

        A malformed SRDF leaves every pair to the sampling (safe: more pairs are checked).
        """
        try:
            pairs = parse_srdf_disabled_pairs(text)
        except InputError as error:
            self._log('error', _cause('robot_description_semantic', str(error)),
                      f'the SRDF from {source} cannot be used: {error}; self-collision pairs '
                      'are chosen by sampling alone until a valid one arrives')
            pairs = frozenset()
        with self._lock:
            self._disabled_pairs = pairs
        self.get_logger().info(f'SRDF from {source}: {len(pairs)} link pairs are never '
                               'checked for self-collision')

    def _on_joint_state(self, msg: JointState) -> None:
        try:
            positions = conv.joint_state_positions(msg)
        except InputError as error:
            with self._lock:
                self._counts['joint_states_refused'] += 1
            self._log('warning', _cause('joint_states', str(error)),
                      f'joint_states refused: {error}')
            return
        with self._lock:
            model = self._model
            if model is not None:  # Other robots' joints are not kept.
                positions = {n: p for n, p in positions.items() if n in model.variable_names}
            elif len(self._positions) + len(positions) > conv.MAX_JOINTS:
                self._positions.clear()  # Before a model, names are bounded, not guessed.
            self._positions.update(positions)
            self._state_time = time.monotonic()
            self._counts['joint_states_received'] += 1

    def _on_raw_markers(self, data: bytes) -> None:
        with self._lock:
            last, keys = self._last_raw.get('obstacles', (None, ()))
            now = time.monotonic()
            if data == last and keys is not None and self._store.refresh(keys, now):
                self._counts['obstacle_messages_received'] += 1
                return
        try:
            msg = deserialize_message(data, MarkerArray)
        except Exception as error:  # A malformed CDR buffer: say so, keep going.
            self._log('warning', 'obstacles:deserialize', f'obstacles: unreadable message: '
                      f'{type(error).__name__}: {error}')
            return
        self._on_markers(msg, data)

    def _on_markers(self, msg: MarkerArray, data: Optional[bytes] = None) -> None:
        self._apply_markers(msg.markers, 'obstacles')
        if data is not None:
            with self._lock:  # Repeats can be skipped when every marker was a plain ADD.
                self._last_raw['obstacles'] = (data, self._store.repeatable(msg.markers))

    def _on_marker(self, msg: Marker) -> None:
        self._apply_markers([msg], 'obstacle')

    def _apply_markers(self, markers, topic: str) -> None:
        with self._lock:
            resolve = self._resolver()
            errors = [self._store.apply(m, time.monotonic(), resolve) for m in markers]
            self._counts['obstacle_messages_received'] += 1
            self._counts['markers_refused'] += sum(e is not None for e in errors)
            self._obstacle_version += 1
            self._lock.notify_all()
        for error in errors:
            if error is not None:
                self._log('warning', f'{topic}:{error.cause}:{_cause("", error.message)}',
                          f'{topic}: {error.message}')

    def _resolver(self) -> conv.FrameResolver:
        """Frames at the current state (call under the lock)."""
        model = self._model
        return conv.frame_resolver(model, model.root_link if model else '',
                                   dict(self._positions) if self._positions else None)

    def _on_goal(self, msg: JointState) -> None:
        with self._lock:
            self._goal_seq += 1
            seq = self._goal_seq
        try:
            positions = conv.joint_state_positions(msg, 'goal')
        except InputError as error:
            self._reject(seq, 'invalid_input', str(error))
            return
        with self._lock:
            refusal = self._refusal()
            if refusal is None:
                obstacles, errors = self._store.snapshot(time.monotonic(), self._resolver())
                superseded = self._pending
                self._pending = _Goal(seq, positions, dict(self._positions), tuple(obstacles),
                                      self._params, self._model, self._model_version,
                                      self._description_version,
                                      disabled_pairs=self._disabled_pairs)
                self._latest_accepted = seq
                counts = {k: str(v) for k, v in self._counts.items()}
                counts['obstacle_entries'] = str(len(self._store))
                counts['joint_state_age'] = f'{time.monotonic() - self._state_time:.6f}'
                self._lock.notify_all()
        if refusal is not None:
            self._reject(seq, *refusal)
            return
        for error in errors:
            self._log('warning', f'obstacles:{error.cause}', error.message)
        if superseded is not None and superseded.seq != seq:
            self._publish_status('preempted', superseded.seq, PREEMPTED,
                                 f'superseded by goal {seq} before planning started')
        self._publish_status('accepted', seq, 'accepted',
                             f'goal {seq} accepted: {len(positions)} joints, '
                             f'{len(obstacles)} obstacles', extra=counts)

    def _refusal(self) -> Optional[Tuple[str, str]]:
        """Why a goal cannot be planned now (call under the lock), or None."""
        if self._model is None:
            return 'no_robot_model', self._model_error
        if not self._positions:
            return 'no_joint_state', (f'no joint state received yet on '
                                      f'{self.resolve_topic_name("joint_states")}')
        age = time.monotonic() - self._state_time
        if self._state_timeout > 0 and age > self._state_timeout:
            return 'stale_joint_state', (f'the newest joint state is {age:.2f} s old '
                                         f'(joint_state_timeout {self._state_timeout} s)')
        return None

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
                    if goal is not None:
                        self._active_seq = goal.seq
                    else:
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
                    self._publish_status('failed', goal.seq, 'internal_error',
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
        if self._closing:
            return
        self.get_logger().info(
            f'compiled kernels ready in {time.monotonic() - began:.1f} s (numba: the first '
            'start after an install compiles them, later starts load them)')

    def _load_model(self, description: _Description) -> None:
        """Parse a robot description (planning thread); goals then use it."""
        try:
            if description.source == 'urdf_path':
                model = RobotModel.from_urdf_file(description.text, description.package_paths)
            else:
                model = RobotModel.from_urdf_string(description.text,
                                                    description.package_paths)
        except Exception as error:  # yourdfpy and trimesh raise more than PlannerError.
            if not isinstance(error, PlannerError):
                error = f'{type(error).__name__}: {error}'
            with self._lock:
                self._model = None
                self._model_version += 1
                self._model_error = f'the robot description from {description.source} ' \
                    f'cannot be used: {error}'
            self._log('error', _cause('robot_description', str(error)), self._model_error)
            return
        with self._lock:
            self._model = model
            self._model_version += 1
            self._model_error = ''
            self._last_raw.clear()
            self._positions = {n: p for n, p in self._positions.items()
                               if n in model.variable_names}
        self.get_logger().info(
            f'robot {model.name!r} from {description.source}: movable joints '
            f'{list(model.variable_names)}, planning frame {model.root_link!r}')
        # The idle thread builds the planning geometry next (_preparation), loading the
        # meshes, hulls and covers and sampling the self-collision pairs before a goal.

    def _preparation(self) -> Optional[_Goal]:
        """A goal-less snapshot whose planning geometry is not built yet (under the lock).

        None when there is no model or joint state yet, or the geometry for the current
        ones is built (or failed to build: the goals then say why).
        """
        if self._model is None or not self._positions:
            return None
        snapshot = _Goal(0, {}, dict(self._positions), (), self._params, self._model,
                         self._model_version, self._description_version,
                         disabled_pairs=self._disabled_pairs)
        key = self._geometry_key_of(snapshot)[0]
        if key in (self._geometry_key, self._unbuildable_key):
            return None
        return snapshot

    def _prepare(self, snapshot: _Goal) -> None:
        """Build the planning geometry for a joint state before a goal needs it."""
        try:
            self._planning_world(snapshot)
        except PlannerError as error:  # each goal then refuses with this reason
            self._unbuildable_key = self._geometry_key_of(snapshot)[0]
            # Rate-limited: held joints that keep moving ask for a new geometry each time.
            self._log('warning', _cause('robot_geometry', str(error)),
                      f'robot geometry: {error}')

    @staticmethod
    def _geometry_key_of(goal: _Goal):
        """The key of a goal's planning geometry, its planned joints and held values.

        The key is (structure, rounded held values); the self-collision pairs sampled for
        one structure serve nearby held values (PAIR_REUSE_TOLERANCE).
        """
        params, base = goal.params, goal.model
        # The node's models are parsed with the default planned joints (every actuated
        # non-mimic joint), the ones an empty planned_joints asks for.
        planned = params.planned_joints or base.joint_names
        held = {}
        for name in base.variable_names:
            if name not in planned and name not in base.mimic and name in goal.state:
                held[name] = goal.state[name]
        structure = (goal.model_version, tuple(planned), params.self_collision,
                     params.random_seed, tuple(sorted(goal.disabled_pairs)))
        key = (structure, tuple(sorted((n, round(v / HELD_TOLERANCE)) for n, v in held.items())))
        return key, planned, held

    def _planning_world(self, goal: _Goal) -> Tuple[RobotModel, RobotGeometry]:
        """The model with the goal's planned and held joints, and its (cached) geometry."""
        params = goal.params
        key, planned, held = self._geometry_key_of(goal)
        if key != self._geometry_key or self._geometry is None:
            model = goal.model.with_joints(planned, held)
            structure = key[0]
            pairs = None
            if self._sampled_pairs is not None:
                sampled_structure, sampled_held, sampled = self._sampled_pairs
                if sampled_structure == structure and sampled_held.keys() == held.keys() \
                        and all(abs(held[n] - v) <= PAIR_REUSE_TOLERANCE
                                for n, v in sampled_held.items()):
                    pairs = sampled
            began = time.monotonic()
            self._geometry = RobotGeometry(model, goal.disabled_pairs, params.self_collision,
                                           seed=params.random_seed, checked_pairs=pairs)
            self._geometry_key = key
            if pairs is None:
                self._sampled_pairs = (structure, dict(held), self._geometry.self_pairs)
                disabled = goal.disabled_pairs
                self.get_logger().info(
                    f'robot geometry for planned joints {list(model.joint_names)} (held '
                    f'{held}): {len(self._geometry.self_pairs)} self-collision link pairs '
                    f'checked ({len(disabled)} disabled by the SRDF); built in '
                    f'{(time.monotonic() - began) * 1e3:.0f} ms')
                unknown = sorted({name for pair in disabled for name in pair}
                                 - set(model.link_names))
                if unknown:
                    self._log('warning', 'srdf:unknown_links',
                              f'the SRDF names links the robot does not have: {unknown} (is '
                              'it for another robot?); its pairs of them are ignored')
        return self._geometry.model, self._geometry

    def _current_goal(self, goal: _Goal) -> Optional[_Goal]:
        """The goal with the robot model parsed since it arrived (its description was pending).

        Obstacles in link frames are placed again with that model. None: no usable model.
        """
        with self._lock:
            if goal.model_version == self._model_version:
                return goal
            if self._model is None:
                return None
            obstacles, _ = self._store.snapshot(time.monotonic(), self._resolver())
            return goal._replace(model=self._model, model_version=self._model_version,
                                 obstacles=tuple(obstacles))

    def _run_goal(self, goal: _Goal) -> None:
        seq = goal.seq
        if self._stopped(goal):
            self._publish_status('preempted', seq, PREEMPTED, self._stop_reason(goal))
            return
        current = self._current_goal(goal)
        if current is None:
            self._reject(seq, 'no_robot_model', self._model_error)
            return
        goal = current
        if goal.replan:
            self._publish_status('replanning', seq, 'obstacles_changed',
                                 f'planning goal {seq} again from the current state')
        else:
            self._publish_status('planning', seq, 'planning', f'planning goal {seq}')
        try:
            model, geometry = self._planning_world(goal)
            q_goal = conv.goal_configuration(goal.positions, model.joint_names,
                                             model.variable_names)
            missing = [n for n in model.joint_names if n not in goal.state]
            if missing:
                raise InputError(f'the joint state has no position for planned joints '
                                 f'{missing}')
            start = np.array([goal.state[n] for n in model.joint_names])
            world = CollisionWorld(geometry, goal.obstacles)
            planner = Planner(world, goal.params)
        except PlannerError as error:
            self._reject(seq, 'invalid_input', str(error))
            return
        result = planner.plan(start, q_goal, should_stop=lambda: self._stopped(goal),
                              measure_clearance=False)
        if result.status == PREEMPTED or (not result.reached and self._stopped(goal)):
            self._publish_status('preempted', seq, PREEMPTED, self._stop_reason(goal),
                                 result)
            return
        if not result.reached and goal.replan:
            self._trajectory_pub.publish(conv.hold_trajectory_msg(
                model.joint_names, start, self.get_clock().now().to_msg(), model.root_link))
            with self._lock:
                self._published = None
            message = (f'goal {seq}: the changed obstacles block the trajectory and no new '
                       f'plan was found ({result.status}: {result.message}); holding the '
                       f'current position')
            self._publish_status('stopped', seq, result.status, message, result)
            self.get_logger().warning(message)
        elif not result.reached:
            self._publish_status('failed', seq, result.status, result.message, result)
            self.get_logger().warning(f'goal {seq}: {result.status}: {result.message}')
        else:
            trajectory = conv.trajectory_to_msg(result, self.get_clock().now().to_msg(),
                                                model.root_link)
            with self._lock:
                self._published = _Published(
                    goal, model, np.asarray(result.trajectory.times),
                    np.asarray(result.trajectory.positions), time.monotonic(),
                    obstacles_fingerprint(goal.obstacles))
                self._lock.notify_all()
            self._trajectory_pub.publish(trajectory)
            # Measured once the trajectory is out: the status reports it, the robot need not
            # wait for it.
            result = dataclasses.replace(result, min_clearance=planner.path_clearance(
                result.trajectory.positions))
            message = result.message
            if goal.replan:
                message = f'replanned around the changed obstacles: {message}'
            stamp = trajectory.header.stamp
            extra = {'trajectory_stamp': f'{stamp.sec}.{stamp.nanosec:09d}'}
            if goal.replan:
                extra['replanned'] = 'true'
            self._publish_status('reached', seq, result.status, message, result, extra=extra)
            self.get_logger().info(
                f'goal {seq}: reached{" (replanned)" if goal.replan else ""}; planning '
                f'{result.planning_time * 1e3:.1f} ms, '
                f'{result.trajectory.duration:.2f} s trajectory of '
                f'{len(result.trajectory.times)} points, min clearance '
                f'{result.min_clearance:.3f} m')
        if self._publish_markers:
            self._markers_pub.publish(self._markers(world, goal, start, q_goal, result))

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
            interval = self._recheck_interval
            with self._lock:  # At most one re-check per interval, however fast markers come.
                self._lock.wait_for(lambda: self._closing, timeout=interval or 1.0)

    def _recheck(self) -> None:
        """Check the rest of the published trajectory against the obstacles now known."""
        with self._lock:
            published = self._published
            if published is None or not self._recheck_interval:
                return
            now = time.monotonic()
            obstacles, _ = self._store.snapshot(now, self._resolver())
            fingerprint = obstacles_fingerprint(obstacles)
        elapsed = now - published.start
        if elapsed > published.times[-1]:
            with self._lock:  # Done: the trajectory has nothing left to check.
                if self._published is published:
                    self._published = None
            return
        if fingerprint == published.fingerprint:
            return
        goal = published.goal
        key, geometry = self._monitor_geometry
        if key is not published.model:
            geometry = RobotGeometry(published.model, (), self_collision=False)
            self._monitor_geometry = (published.model, geometry)
        remaining = remaining_path(published.times, published.positions, elapsed)
        try:
            world = CollisionWorld(geometry, obstacles)
            valid, _ = Planner(world, goal.params).path_valid(remaining)
        except PlannerError as error:
            valid = False
            self.get_logger().warning(f'goal {goal.seq}: re-check failed: {error}')
        with self._lock:
            if self._published is not published:
                return  # A newer trajectory was published meanwhile.
            if valid:
                self._published = published._replace(fingerprint=fingerprint)
                return
            self._published = None
            stale = self._latest_accepted != goal.seq or self._pending is not None
            # A replan needs a fresh state to start from, as a new goal does.
            refusal = None if stale else self._refusal()
            if not stale and refusal is None:
                self._pending = goal._replace(state=dict(self._positions),
                                              obstacles=tuple(obstacles), replan=True)
                self._lock.notify_all()
        if stale:
            return  # A newer goal is already on its way.
        if refusal is not None:
            # No trustworthy state to hold or replan from: an empty trajectory, which
            # trajectory controllers take as "stop and hold where you are".
            self._trajectory_pub.publish(conv.stop_trajectory_msg(
                published.model.joint_names, self.get_clock().now().to_msg(),
                published.model.root_link))
            self._publish_status('stopped', goal.seq, refusal[0],
                                 f'goal {goal.seq}: the obstacles changed and now collide with '
                                 f'the rest of its trajectory, and it cannot be replanned: '
                                 f'{refusal[1]}; published an empty trajectory (stop)')
            return
        self._publish_status('blocked', goal.seq, 'obstacles_changed',
                             f'goal {goal.seq}: the obstacles changed and now collide with '
                             f'the rest of its trajectory (at {elapsed:.2f} s of '
                             f'{published.times[-1]:.2f} s); replanning from the current '
                             f'state')

    def _markers(self, world, goal: _Goal, start, q_goal, result) -> MarkerArray:
        model = world.model
        link = (goal.params.attractive_links or default_attractive_links(model) or
                [model.link_names[-1]])[-1]
        positions = result.trajectory.positions if result.trajectory is not None \
            else result.path
        index = model.link_index(link)
        path = np.array([model.link_pose_array(q)[index, :3, 3] for q in positions])
        points, forces = conv.start_forces(world, goal.params, start, q_goal)
        return conv.plan_markers(model.root_link, world.obstacles, path, points, forces,
                                 stamp=self.get_clock().now().to_msg())

    def _stopped(self, goal: _Goal) -> bool:
        """True when a newer goal, a new robot or shutdown makes this plan moot."""
        return (self._closing or self._latest_accepted != goal.seq
                or self._description_version != goal.description_version)

    def _stop_reason(self, goal: _Goal) -> str:
        if self._closing:
            return 'the node is shutting down'
        if self._description_version != goal.description_version:
            return 'abandoned: a new robot description arrived'
        return f'pre-empted by goal {self._latest_accepted}'

    # --- output -------------------------------------------------------------------------

    def _reject(self, seq: int, status: str, message: str) -> None:
        self._log('warning', _cause('goal', message), f'goal {seq} refused: {message}')
        self._publish_status('rejected', seq, status, message)

    def _publish_status(self, state: str, seq: int, status: str, message: str,
                        result=None, extra=None) -> None:
        model = self._model
        msg = conv.status_to_msg(state, seq, name=self.get_fully_qualified_name(),
                                 hardware_id=model.name if model is not None else '',
                                 status=status, message=message, result=result, extra=extra)
        try:
            self._status_pub.publish(msg)
        except Exception as error:  # The context may be shutting down.
            self.get_logger().debug(f'status not published: {error}')

    def destroy_node(self) -> None:
        """Stop the planning thread (pre-empting its plan), then destroy the node."""
        with self._lock:
            self._closing = True
            self._lock.notify_all()
        self._worker.join(timeout=5.0)
        self._monitor.join(timeout=5.0)
        self._state_taker.close()
        self._state_node.destroy_node()
        super().destroy_node()


def main(args=None) -> None:
    """Console-script entry: run the node until shut down."""
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = PlannerNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except PlannerError as error:
        rclpy.logging.get_logger(NODE_NAME).fatal(f'cannot start: {error}')
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if code:
        raise SystemExit(code)


if __name__ == '__main__':
    main()
