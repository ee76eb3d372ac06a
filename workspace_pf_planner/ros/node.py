# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planner as an rclpy node: wiring between topics, parameters and the planner core.

Callbacks only convert messages, take a snapshot under one lock and hand work to one
planning thread, which parses robot descriptions, plans and publishes. So joint states and
obstacles keep flowing while a plan runs, a new goal pre-empts the running plan, and every
plan sees one consistent snapshot of robot, state, obstacles and parameters. What to say
and when to replan or stop is decided in ``workspace_pf_planner.supervisor``.
docs/NODE.md describes the interface.
"""

import math
import threading
import time
from typing import Dict, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from ..collision.attached import attach
from ..exceptions import InputError, ParameterError, PlannerError
from ..execution.commanded import CommandedMotion
from ..perception.frames import FrameTree
from ..perception.held_geometry import HeldGeometry
from ..perception.scene_inputs import check_frames, CloudInputs
from ..supervisor import descriptions, execution, goals, pose_goals
from ..supervisor.geometry_cache import GeometryCache
from ..supervisor.goals import Goal, Refusal
from ..supervisor.rate_limited_log import log_cause, RateLimitedLog
from ..supervisor.recheck import Published, RemainderCheck
from . import conversions as conv
from .attached_intake import HeldObjects
from .commanding import Commanding
from .goal_running import GoalRunning
from .pose_goal_intake import PoseGoalIntake
from .message_taker import MessageTaker
from .obstacle_store import frame_resolver, FrameResolver
from .parameters import (declare_parameters, read_execution_settings, read_perception_settings,
                         read_planner_parameters, read_settings, parameter_value,
                         validate)
from .perceived_store import framed_resolver, PerceivedStore
from .perception_markers import cloud_marker, held_object_markers

NODE_NAME = 'workspace_pf_planner'
NO_MODEL = ('no robot description received yet (robot_description topic, robot_description '
            'or urdf_path parameter)')

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                      history=HistoryPolicy.KEEP_LAST)
# A goal's final status is its answer: a subscriber behind by a few goals' progress statuses
# (accepted, planning, executing...) must still get it, so the writer keeps more than 10.
STATUS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                    history=HistoryPolicy.KEEP_LAST)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL, history=HistoryPolicy.KEEP_LAST)
# Best effort receives from reliable and best-effort joint state publishers alike. Depth 100:
# while a plan runs they are taken 10 times a second (MessageTaker), and a 1 kHz publisher
# then still loses none.
SENSOR = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT,
                    history=HistoryPolicy.KEEP_LAST)
# Best effort so that camera drivers connect; depth 1: each cloud replaces the previous one,
# so a cloud that waits behind a newer one is worth nothing.
CLOUD = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                   history=HistoryPolicy.KEEP_LAST)
# How often a goal that came with a stale joint state looks for a new one [s].
STATE_WAIT_POLL = 0.01


class PlannerNode(GoalRunning, Commanding, PoseGoalIntake, Node):
    """Plans a joint trajectory to each goal, from the latest joint state, around obstacles."""

    def __init__(self, **kwargs):
        """Declare parameters, create topics and start the planning thread.

        Raises:
            ParameterError: the parameters given at start-up do not form a valid set.
        """
        super().__init__(NODE_NAME, **kwargs)
        self._log = RateLimitedLog(self.get_logger())
        self._lock = threading.Condition()
        self._closing = False
        declare_parameters(self)
        self._params = read_planner_parameters(self)
        self._settings = read_settings(self)
        self._execution_settings = read_execution_settings(self)
        self._perception = read_perception_settings(self)
        frames_error = check_frames(self._perception.world_frame,
                                    self._perception.world_to_planning_frame,
                                    self._perception.static_frames)
        if frames_error is not None:
            raise ParameterError(frames_error)
        self.add_on_set_parameters_callback(lambda p: validate(
            self._current_params(), p, self._frame_parameters()))
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._model, self._model_version, self._model_error = None, 0, NO_MODEL
        self._positions: Dict[str, float] = {}
        self._velocities: Dict[str, float] = {}  # measured, where joint_states carry them
        self._state_time = -math.inf  # time.monotonic() of the newest joint state [s]
        # The newest point cloud (its layer is one more part of every obstacle snapshot),
        # the frames markers and clouds may come in, and the objects the robot holds.
        self._cloud = CloudInputs(self._perception)
        self._store = PerceivedStore(self._cloud, self._settings.package_paths,
                                     limits=self._settings.mesh_limits)
        self._frames: Tuple[Optional[Tuple], Optional[FrameTree]] = (None, None)
        self._held = HeldObjects()
        self._held_geometry = HeldGeometry()
        self._cloud_markers_at = -math.inf  # time.monotonic() of the last cloud marker [s]
        self._cloud_intake = False  # a cloud is being taken (the first may compile kernels)
        self._cloud_report: Dict[str, str] = {}
        self._goal_seq = self._latest_accepted = 0
        self._pending: Optional[Goal] = None
        self._working = False  # the planning thread handles a description or a goal
        self._geometry_cache = GeometryCache()
        self._disabled_pairs = frozenset()  # an SRDF's disable_collisions: never checked
        self._description_version = self._obstacle_version = 0
        self._published: Optional[Published] = None
        # What the controller runs now (the last message sent), the brake among them that a
        # plan must follow, and the trajectory whose execution is followed.
        self._commanded: Optional[CommandedMotion] = None
        self._commanded_joints: Optional[Tuple[str, ...]] = None
        self._brake: Optional[execution.Brake] = None
        # How far ahead of now a stop is computed: how long computing the last one took [s].
        self._brake_lead = 0.0
        self._execution: Optional[execution.Following] = None
        self._published_model = None
        # Received and refused messages, reported in each 'accepted' status [count].
        self._counts = dict.fromkeys(('joint_states_received', 'joint_states_refused',
                                      'obstacle_messages_received', 'markers_refused',
                                      'clouds_received', 'clouds_refused',
                                      'attached_refused'), 0)
        # Raw: a byte-identical repeat of the last array (a scene republished as it is) is
        # recognised without deserializing it, the costly part of a large scene.
        self._last_raw: Dict[str, Tuple[bytes, Tuple]] = {}
        self._trajectory_pub = self.create_publisher(JointTrajectory, 'joint_trajectory',
                                                     RELIABLE)
        self._status_pub = self.create_publisher(DiagnosticStatus, '~/status', STATUS)
        self._markers_pub = self.create_publisher(MarkerArray, '~/markers', LATCHED)
        self.create_subscription(String, 'robot_description', self._on_description, LATCHED)
        # MoveIt's move_group publishes the SRDF so, beside the URDF.
        self.create_subscription(String, 'robot_description_semantic', lambda msg: self.
                                 _take_semantic(msg.data, 'the robot_description_semantic '
                                                'topic'), LATCHED)
        # Joint states (50 Hz and more) are taken in a thread of their own (MessageTaker), not
        # by the executor. The topic is resolved by this node, so its remappings apply.
        self._state_node = Node(f'{NODE_NAME}_joint_states', namespace=self.get_namespace(),
                                context=self.context, start_parameter_services=False,
                                use_global_arguments=False)
        self._state_taker = MessageTaker(self._state_node, JointState,
                                         self.resolve_topic_name('joint_states'), SENSOR,
                                         self._on_joint_state, self.get_logger(),
                                         busy=lambda: self._working)
        self.create_subscription(MarkerArray, 'obstacles', self._on_raw_markers, RELIABLE,
                                 raw=True)
        self.create_subscription(Marker, 'obstacle', self._on_marker, RELIABLE)
        self.create_subscription(MarkerArray, 'attached_objects', self._on_attached, RELIABLE)
        # Clouds (30 Hz, megabytes each) are taken in a thread of their own, as joint states
        # are: the executor stays free for goals, and the compiled filters release the GIL.
        self._cloud_node = Node(f'{NODE_NAME}_pointcloud', namespace=self.get_namespace(),
                                context=self.context, start_parameter_services=False,
                                use_global_arguments=False)
        self._cloud_taker = MessageTaker(self._cloud_node, PointCloud2,
                                         self.resolve_topic_name('pointcloud'), CLOUD,
                                         self._on_cloud, self.get_logger(),
                                         busy=lambda: False)
        self.create_subscription(JointState, '~/goal', self._on_goal, RELIABLE)
        self._group_states: Dict[str, Dict[str, float]] = {}  # the SRDF's named goals
        self.create_subscription(PoseStamped, '~/pose_goal', self._on_pose_goal, RELIABLE)
        self.create_subscription(String, '~/named_goal', self._on_named_goal, RELIABLE)
        self._semantic_from_parameters()
        self._description = descriptions.initial_description(
            self.get_parameter('robot_description').value, self._params.urdf_path,
            self._settings.package_paths)
        # The re-check has its own thread and robot geometry (RobotGeometry is not
        # thread-safe), so it never waits for a plan nor shares the planner's shapes.
        self._remainder = RemainderCheck()
        threads = [threading.Thread(target=target, name=name, daemon=True) for target, name in
                   ((self._load_kernels, 'kernels'), (self._work, 'planner'),
                    (self._watch, 'recheck'))]
        self._worker, self._monitor = threads[1:]
        for thread in threads:
            thread.start()
        self._state_taker.start()
        self._cloud_taker.start()
        self.get_logger().info(
            f'ready: goals on {self.resolve_topic_name("~/goal")}, trajectories on '
            f'{self.resolve_topic_name("joint_trajectory")}')

    # --- parameters ---------------------------------------------------------------------

    def _current_params(self):
        with self._lock:
            return self._params

    def _frame_parameters(self):
        return {name: parameter_value(self.get_parameter(name))
                for name in ('world_frame', 'world_to_planning_frame', 'static_frames')}

    def _apply_parameters(self, parameters) -> None:
        """Take validated changes; the next goal plans with them."""
        params, settings = read_planner_parameters(self), read_settings(self)
        execution_settings = read_execution_settings(self)
        perception = read_perception_settings(self)
        with self._lock:
            self._params, self._settings = params, settings
            self._execution_settings = execution_settings
            self._perception = perception
            self._cloud.configure(perception)
            self._store.package_paths = settings.package_paths
            self._store.limits = settings.mesh_limits
        self.get_logger().info('parameters changed: ' + ', '.join(
            f'{p.name}={p.value!r}' for p in parameters))

    # --- robot descriptions -------------------------------------------------------------

    def _on_description(self, msg: String) -> None:
        with self._lock:
            self._description = descriptions.Description('topic', msg.data,
                                                         self._settings.package_paths)
            self._description_version += 1  # Abandons the plan in flight.
            self._lock.notify_all()

    def _semantic_from_parameters(self) -> None:
        """Take the robot_description_semantic parameter's SRDF, else srdf_path's file."""
        text = self.get_parameter('robot_description_semantic').value
        path = self.get_parameter('srdf_path').value
        if text:
            self._take_semantic(text, 'the robot_description_semantic parameter')
        elif path:
            text, error = descriptions.read_srdf_file(path)
            if error is not None:
                self._log('error', 'srdf_path', f'cannot read srdf_path {path!r}: {error}; '
                          'every link pair is sampled for self-collision checks instead')
                return
            self._take_semantic(text, f'srdf_path {path!r}')

    def _take_semantic(self, text: str, source: str) -> None:
        """Take an SRDF's disabled link pairs; the next planning geometry leaves them out."""
        pairs, error = descriptions.parse_semantic(text)
        if error is not None:
            self._log('error', log_cause('robot_description_semantic', str(error)),
                      f'the SRDF from {source} cannot be used: {error}; self-collision pairs '
                      'are chosen by sampling alone until a valid one arrives')
        states = pose_goals.group_states_or_none(text)
        with self._lock:
            self._disabled_pairs = pairs
            self._group_states = states
        self.get_logger().info(f'SRDF from {source}: {len(pairs)} link pairs are never '
                               'checked for self-collision')

    # --- joint states and obstacles -----------------------------------------------------

    def _on_joint_state(self, msg: JointState) -> None:
        try:
            positions = conv.joint_state_positions(msg)
        except InputError as error:
            with self._lock:
                self._counts['joint_states_refused'] += 1
            self._log('warning', log_cause('joint_states', str(error)),
                      f'joint_states refused: {error}')
            return
        with self._lock:
            model = self._model
            if model is not None:  # Other robots' joints are not kept.
                positions = {n: p for n, p in positions.items() if n in model.variable_names}
            elif len(self._positions) + len(positions) > conv.MAX_JOINTS:
                self._positions.clear()  # Before a model, names are bounded, not guessed.
            self._positions.update(positions)
            self._velocities.update(conv.joint_state_velocities(msg))
            self._state_time = time.monotonic()
            self._counts['joint_states_received'] += 1
            following = self._execution is not None
        if following:
            stamp = msg.header.stamp
            when = stamp.sec + stamp.nanosec * 1e-9 if stamp.sec or stamp.nanosec else \
                self._now()
            self._follow_execution(positions, conv.joint_state_velocities(msg), when)

    def _on_raw_markers(self, data: bytes) -> None:
        with self._lock:
            last, keys = self._last_raw.get('obstacles', (None, ()))
            if data == last and keys is not None and self._store.refresh(keys,
                                                                         time.monotonic()):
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
                self._log('warning', f'{topic}:{error.cause}:{log_cause("", error.message)}',
                          f'{topic}: {error.message}')

    def _resolver(self) -> FrameResolver:
        """Return the frames at the current state (call under the lock)."""
        model = self._model
        resolve = frame_resolver(model, model.root_link if model else '',
                                 dict(self._positions) if self._positions else None)
        return framed_resolver(resolve, self._frame_tree())

    def _frame_tree(self) -> Optional[FrameTree]:
        """Return the world and static frames over the robot's root (call under the lock)."""
        model, settings = self._model, self._perception
        if model is None:
            return None
        key = (model.root_link, settings.world_frame, settings.world_to_planning_frame,
               settings.static_frames)
        if self._frames[0] != key:
            try:
                tree = settings.frames(model.root_link)
            except InputError as error:
                tree = None
                self._log('error', log_cause('frames', str(error)),
                          f'world_frame and static_frames cannot be used with planning frame '
                          f'{model.root_link!r}: {error}')
            self._frames = (key, tree)
        return self._frames[1]

    # --- point clouds and held objects --------------------------------------------------

    def _on_cloud(self, msg: PointCloud2) -> None:
        """Take a cloud as the newest obstacle layer, or refuse it with the reason."""
        with self._lock:
            self._cloud_intake = True
        try:
            self._take_cloud(msg)
        finally:
            with self._lock:
                self._cloud_intake = False
                self._lock.notify_all()

    def _take_cloud(self, msg: PointCloud2) -> None:
        received = time.monotonic()
        with self._lock:
            self._counts['clouds_received'] += 1
            model, positions = self._model, dict(self._positions)
        error = None
        if model is None:
            error = 'no robot model yet: the self filter needs the robot'
        elif any(n not in positions for n in model.joint_names):
            error = ('no joint state of every joint yet: the self filter needs the robot\'s '
                     'pose')
        else:
            q = [positions[n] for n in model.joint_names]
            try:
                take = self._cloud.layer_of(msg, model, model.link_pose_array(q),
                                            time.monotonic)
            except InputError as refusal:
                error = str(refusal)
        if error is not None:
            with self._lock:
                self._counts['clouds_refused'] += 1
                self._cloud_report['pointcloud_refusal'] = error
            self._log('warning', log_cause('pointcloud', error), f'pointcloud refused: {error}')
            return
        layer = take.layer
        with self._lock:
            if self._model is not model:
                return  # a new robot arrived meanwhile: its self filter differs
            self._cloud.put(layer, received)
            self._cloud_report.update(
                cloud_points=str(layer.points_in), cloud_cells=str(len(layer.cells)),
                cloud_boxes=str(len(layer.box_centres)),
                cloud_grid_yaw=f'{layer.grid_yaw:.4f}',
                cloud_intake_time=f'{take.seconds:.6f}')
            self._obstacle_version += 1
            self._lock.notify_all()
            interval = self._perception.marker_interval
            due = interval > 0 and received - self._cloud_markers_at >= interval
            if due:
                self._cloud_markers_at = received
        if due and self._settings.publish_markers:
            self._publish_perception_markers()

    def _on_attached(self, msg: MarkerArray) -> None:
        """Attach, replace or detach held objects; refused markers are logged."""
        with self._lock:
            model, settings = self._model, self._settings
            touch = self._perception.attach_touch_links
            errors = [self._held.apply(m, model, touch, settings.package_paths,
                                       settings.mesh_limits) for m in msg.markers]
            self._counts['attached_refused'] += sum(e is not None for e in errors)
            self._lock.notify_all()
        for error in errors:
            if error is not None:
                self._log('warning', f'attached_objects:{error.cause}:'
                          f'{log_cause("", error.message)}', f'attached_objects: {error.message}')
        if self._settings.publish_markers:
            self._publish_perception_markers()

    def _publish_perception_markers(self) -> None:
        """Publish the filtered cloud and the held objects on ~/markers."""
        with self._lock:
            model, positions = self._model, dict(self._positions)
            layer = self._cloud.layer(time.monotonic())
            objects = self._held.valid_for(model) if model is not None else ()
        if model is None:
            return
        stamp = self.get_clock().now().to_msg()
        markers = [cloud_marker(layer, model.root_link, stamp)]
        if objects and all(n in positions for n in model.joint_names):
            try:
                held = attach(model, objects)
            except InputError:
                held = None  # the goal that plans with them says why
            if held is not None:
                markers += held_object_markers(held, np.array(
                    [positions[n] for n in model.joint_names]), model.root_link, stamp).markers
        self._markers_pub.publish(MarkerArray(markers=markers))

    # --- goals --------------------------------------------------------------------------

    def _on_goal(self, msg: JointState) -> None:
        with self._lock:
            self._goal_seq += 1
            seq = self._goal_seq
        try:
            positions = conv.joint_state_positions(msg, 'goal')
        except InputError as error:
            self._reject(seq, 'invalid_input', str(error))
            return
        self._admit(seq, positions)

    def _admit(self, seq: int, positions, pose=None) -> None:
        """Take goal ``seq`` for planning with a snapshot of the state, or refuse it.

        ``positions``: the joint goal by name (empty for a pose goal); ``pose``: a pose goal.
        """
        self._await_fresh_state()
        with self._lock:
            refusal = self._refusal()
            if refusal is None:
                obstacles, errors = self._store.snapshot(time.monotonic(), self._resolver())
                snapshot = self._snapshot(seq, positions, obstacles)
                if pose is not None:
                    snapshot = snapshot._replace(pose=pose)
                replaced, self._pending = self._pending, snapshot
                goal, self._latest_accepted = self._pending, seq
                counts = {k: str(v) for k, v in self._counts.items()}
                counts['obstacle_entries'] = str(len(self._store))
                counts['attached_objects'] = str(len(goal.attached))
                counts.update(self._cloud_report)
                counts['joint_state_age'] = f'{time.monotonic() - self._state_time:.6f}'
                self._lock.notify_all()
        if refusal is not None:
            self._reject(seq, *refusal)
            return
        for error in errors:
            self._log('warning', f'obstacles:{error.cause}', error.message)
        superseded = goals.superseded(replaced, seq)
        if superseded is not None:
            self._say(replaced.seq, superseded)
        self._say(seq, goals.accepted(goal), extra=counts)

    def _snapshot(self, seq: int, positions, obstacles) -> Goal:
        """Return a goal of the current robot, state and parameters (call under the lock)."""
        held = self._held.valid_for(self._model) if self._model is not None else ()
        return Goal(seq, positions, dict(self._positions), tuple(obstacles), self._params,
                    self._model, self._model_version, self._description_version,
                    disabled_pairs=self._disabled_pairs, attached=held)

    def _planning_world(self, goal: Goal):
        """Return the planning model and geometry of ``goal``, holding its attached objects.

        Extends ``GoalRunning._planning_world``: the held objects are collision elements of
        their links, in the plan, its verification and the re-check of its trajectory.
        """
        model, geometry = super()._planning_world(goal)
        return self._held_geometry.get(geometry, goal.attached, goal.disabled_pairs,
                                       goal.params)

    def _await_fresh_state(self) -> None:
        """Wait up to ``joint_state_timeout`` for a joint state when the newest is older.

        A goal may be taken while this process's own threads hold the joint states back (a
        busy GIL, the taking thread's pause): a state that then arrives shows the arm is
        still reporting, and the goal starts from it instead of being refused.
        """
        arrived = time.monotonic()
        timeout = self._settings.state_timeout
        while True:
            with self._lock:
                stale = self._positions and timeout > 0 and \
                    time.monotonic() - self._state_time > timeout
            if not stale or time.monotonic() - arrived >= timeout or self._closing:
                return
            time.sleep(STATE_WAIT_POLL)

    def _refusal(self) -> Optional[Refusal]:
        """Return why a goal cannot be planned now (call under the lock), or None."""
        return goals.refusal(self._model, self._model_error, self._positions,
                             time.monotonic() - self._state_time, self._settings.state_timeout,
                             self.resolve_topic_name('joint_states'))

    # --- output -------------------------------------------------------------------------

    def _reject(self, seq: int, status: str, message: str) -> None:
        self._log('warning', log_cause('goal', message), f'goal {seq} refused: {message}')
        self._publish_status(goals.GoalState.REJECTED, seq, status, message)

    def _say(self, seq: int, announcement: goals.Announcement, result=None,
             extra=None) -> None:
        self._publish_status(announcement.state, seq, announcement.status,
                             announcement.message, result, extra)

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
        self._cloud_taker.close()
        self._cloud_node.destroy_node()
        super().destroy_node()


def main(args=None) -> None:
    """Run the node until shut down (the console-script entry)."""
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
