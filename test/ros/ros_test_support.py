# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Helpers of the ros/ tests: markers, a reached plan, and the end-to-end tests' graph.

The end-to-end modules share the colcon install, its node started as a process, the isolated
DDS domain and the test's client node (publishers, collected messages, waits).
"""

import contextlib
import os
from pathlib import Path
import shlex
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Point, PoseStamped
import numpy as np
import pytest
from rcl_interfaces.msg import Log, Parameter as ParameterMsg, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, PointCloud2, PointField
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.processes import stop_process
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.spinning import SpinningThread

REPO_ROOT = Path(__file__).resolve().parents[2]
PACKAGE = 'workspace_pf_planner'
NODE = '/workspace_pf_planner'
VENV_BIN = Path(sys.executable).parent
BUILD_TIMEOUT = 600  # [s]
WAIT = 20.0  # longest wait for one expected message [s]; discovery can take seconds
KERNEL_WAIT = 180.0  # a fresh install compiles the kernels at the node's first start [s]
ROBOT_DISCOVERY = 3.0  # time for the planner node to take a new robot process's states [s]


def make_marker(kind, scale=(1.0, 1.0, 1.0), ns='test', marker_id=1, frame='base_link',
                position=(0.0, 0.0, 0.0), orientation=(0.0, 0.0, 0.0, 1.0), points=()):
    """Return an ADD marker of ``kind`` with the given fields."""
    marker = Marker(ns=ns, id=marker_id, type=kind, action=Marker.ADD)
    marker.header.frame_id = frame
    marker.scale.x, marker.scale.y, marker.scale.z = scale
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = position
    o = marker.pose.orientation
    o.x, o.y, o.z, o.w = orientation
    marker.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points]
    return marker


def root_only(frame):
    """Resolve only the planning frame base_link (a FrameResolver without a robot)."""
    return np.eye(4) if frame == 'base_link' else None


def reached_plan(model):
    """Return (world, params, result) of a reached plan of the two-link arm around a ball."""
    params = PlannerParameters.from_yaml(str(REPO_ROOT / 'config' / 'two_link.yaml'))
    world = CollisionWorld(RobotGeometry(model), [Obstacle(
        'ball', 'sphere', pose_matrix((1.76, 1.33, 0.0)), radius=0.15)])
    result = Planner(world, params).plan(np.zeros(2), np.array([1.6, -0.6]))
    assert result.reached, result.message
    return world, params, result


# --- the end-to-end graph: an install, its processes, the test's client ---------------------

def clean_env():
    """Return the environment with the venv first on PATH and no source-tree PYTHONPATH."""
    env = dict(os.environ)
    env['PATH'] = str(VENV_BIN) + os.pathsep + env.get('PATH', '')
    for name in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH'):
        env.pop(name, None)
    return env


@contextlib.contextmanager
def isolated_domain():
    """Use an isolated DDS domain on loopback (101..200, from the pid); yield its id."""
    saved = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ['ROS_DOMAIN_ID'] = str(101 + os.getpid() % 100)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    try:
        yield int(os.environ['ROS_DOMAIN_ID'])
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def colcon_workspace(ws: Path) -> Path:
    """Build the repository with colcon into the workspace ``ws``; return it."""
    proc = subprocess.run(
        [str(VENV_BIN / 'colcon'), '--log-base', str(ws / 'log'), 'build',
         '--base-paths', str(REPO_ROOT), '--build-base', str(ws / 'build'),
         '--install-base', str(ws / 'install')],
        cwd=ws, env=clean_env(), capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert proc.returncode == 0, f'colcon build failed:\n{proc.stdout}\n{proc.stderr}'
    return ws


def compile_installed_kernels(ws: Path) -> None:
    """Compile the install's numba kernels once, as the scripts do for the source tree.

    The node then loads them in about a second instead of compiling them at its first start.
    """
    setup = shlex.quote(str(ws / 'install' / 'setup.bash'))
    proc = subprocess.run(
        ['bash', '-c', f'source {setup} && exec python -c "from workspace_pf_planner.planning.'
         f'warmup import load_compiled_kernels; load_compiled_kernels()"'],
        cwd=ws, env=clean_env(), capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert proc.returncode == 0, f'compiling the kernels failed:\n{proc.stderr}'


def installed(ws: Path, name: str) -> Path:
    """Return the installed executable ``name`` (where ``ros2 run`` finds it)."""
    return ws / 'install' / PACKAGE / 'lib' / PACKAGE / name


def installed_share(ws: Path) -> Path:
    """Return the installed package share (its config/)."""
    return ws / 'install' / PACKAGE / 'share' / PACKAGE


def start_installed(ws: Path, arguments, stdout=subprocess.DEVNULL) -> subprocess.Popen:
    """Start an installed executable and its arguments with the install's setup sourced."""
    command = ' '.join(shlex.quote(str(a)) for a in arguments)
    setup = shlex.quote(str(ws / 'install' / 'setup.bash'))
    env = clean_env()
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '1'
    return subprocess.Popen(['bash', '-c', f'source {setup} && exec {command}'], cwd=ws,
                            env=env, stdout=stdout, stderr=subprocess.STDOUT,
                            start_new_session=True)


def source_emulator(names, values):
    """Return the command of the emulated controller from the source tree, and its env."""
    return ([sys.executable, '-m', 'workspace_pf_planner.emulator.jtc_node', '--ros-args',
             '-p', f'joints:={names!r}'.replace("'", '"'),
             '-p', f'initial_positions:={values!r}', '-p', 'state_rate:=100.0'],
            dict(os.environ, PYTHONPATH=str(REPO_ROOT)))


class Client:
    """The test's side of the graph: publishers, collected messages and waits.

    ``emulator`` gives the emulated controller's process: a function of the joint names and
    positions returning (command, env); default: the source tree's ``jtc_node``.
    """

    def __init__(self, context, emulator=source_emulator):
        """Create the test's node and spin it in a thread."""
        self.node = rclpy.create_node('planner_node_test', context=context)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        rosout = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
        n = self.node
        self.emulator = emulator
        self.description = n.create_publisher(String, 'robot_description', latched)
        self.semantic = n.create_publisher(String, 'robot_description_semantic', latched)
        self.joint_states = n.create_publisher(JointState, 'joint_states', 10)
        self.obstacles = n.create_publisher(MarkerArray, 'obstacles', 10)
        self.obstacle = n.create_publisher(Marker, 'obstacle', 10)
        self.goal = n.create_publisher(JointState, f'{NODE}/goal', 10)
        self.pose_goal = n.create_publisher(PoseStamped, f'{NODE}/pose_goal', 10)
        self.named_goal = n.create_publisher(String, f'{NODE}/named_goal', 10)
        self.cond = threading.Condition()
        self.statuses, self.trajectories, self.logs = [], [], []
        n.create_subscription(DiagnosticStatus, f'{NODE}/status',
                              lambda m: self._add(self.statuses, m), 10)
        n.create_subscription(JointTrajectory, 'joint_trajectory',
                              lambda m: self._add(self.trajectories, m), 10)
        n.create_subscription(Log, '/rosout', lambda m: self._add(self.logs, m)
                              if m.name == PACKAGE else None, rosout)
        self.set_client = n.create_client(SetParameters, f'{NODE}/set_parameters')
        self.get_client = n.create_client(GetParameters, f'{NODE}/get_parameters')
        self.robot = None  # the emulated joint_trajectory_controller's process, once started
        self.robot_states, self.refusals = [], []
        n.create_subscription(JointState, 'joint_states', self._on_robot_state, 100)
        n.create_subscription(String, 'jtc_emulator/refusals',
                              lambda m: self._add(self.refusals, m.data), 10)
        self.scene_markers = None  # MarkerArray published by the timer, once set
        self.ticks = 0
        n.create_timer(0.05, self._tick)
        self.spinning = SpinningThread(context, [n])

    def close(self):
        """Stop the robot and the executor, destroy the node."""
        self.stop_robot()
        self.spinning.stop()
        self.node.destroy_node()

    def _add(self, bucket, msg):
        with self.cond:
            bucket.append(msg)
            self.cond.notify_all()

    def start_robot(self, positions):
        """(Re)start the emulated controller, its own process, at rest at ``positions``."""
        self.stop_robot()
        with self.cond:
            self.robot_states, self.refusals = [], []
        names = list(positions)
        command, env = self.emulator(names, [float(positions[n]) for n in names])
        self.robot = subprocess.Popen(command, cwd=REPO_ROOT, env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True)
        self.wait(lambda: len(self.robot_states) > 0, 'the emulated controller\'s joint states')
        # The planner node discovers the new process too, which may take it a few seconds.
        time.sleep(ROBOT_DISCOVERY)

    def stop_robot(self):
        """Stop the emulated controller: no joint states any more."""
        if self.robot is not None:
            stop_process(self.robot)
            self.robot = None

    def fresh_state(self, timeout=WAIT):
        """Return the first joint state stamped after now (the controller's clock is ours).

        A status can overtake the joint states queued behind it in this process's executor,
        so the newest state received may be older than what the status speaks of.
        """
        since = time.time()

        def stamp(state):
            return state.header.stamp.sec + state.header.stamp.nanosec * 1e-9

        self.wait(lambda: self.robot_states and stamp(self.robot_states[-1]) >= since,
                  'a joint state newer than the last status', timeout)
        with self.cond:
            return self.robot_states[-1]

    def _on_robot_state(self, msg):
        with self.cond:
            self.robot_states.append(msg)
            self.cond.notify_all()

    def _tick(self):
        if self.scene_markers is not None and self.ticks % 4 == 0:
            self.obstacles.publish(self.scene_markers)
        with self.cond:
            self.ticks += 1
            self.cond.notify_all()

    def wait(self, predicate, what, timeout=WAIT):
        """Wait until ``predicate()`` (called under the lock) holds; fail naming ``what``."""
        with self.cond:
            if not self.cond.wait_for(predicate, timeout):
                pytest.fail(f'timed out after {timeout} s waiting for {what}')

    def wait_ticks(self, count):
        """Wait for ``count`` more timer ticks (joint states and obstacles published)."""
        with self.cond:
            target = self.ticks + count
        self.wait(lambda: self.ticks >= target, f'{count} timer ticks')

    def send(self, publisher, msg):
        """Publish a goal message; returns the number of status messages seen before it."""
        with self.cond:
            mark = len(self.statuses)
        publisher.publish(msg)
        return mark

    def send_goal(self, positions, names=None):
        """Publish a joint goal; returns the number of status messages seen before it."""
        names = list(positions) if names is None else names
        return self.send(self.goal, JointState(name=names, position=list(positions.values())))

    def goal_id(self, mark):
        """Return the id of the goal sent after ``mark`` (its accepted or rejected status)."""
        def first():
            return [conv.status_values(s)['goal_id'] for s in self.statuses[mark:]
                    if conv.status_values(s)['state'] in ('accepted', 'rejected')]
        self.wait(first, 'the goal\'s accepted or rejected status')
        with self.cond:
            return first()[0]

    def final_status(self, mark, timeout=WAIT):
        """Return the first final (not accepted/planning) status of the goal sent after ``mark``.

        The goal is the one of the first status after ``mark`` that accepts or refuses one;
        statuses of earlier goals' executions are passed over.
        """
        def goal_id():
            for s in self.statuses[mark:]:
                values = conv.status_values(s)
                if values['state'] in ('accepted', 'rejected'):
                    return values['goal_id']
            return None

        def final():
            wanted = goal_id()
            return [s for s in self.statuses[mark:]
                    if conv.status_values(s)['goal_id'] == wanted and
                    conv.status_values(s)['state'] not in ('accepted', 'planning')]
        self.wait(lambda: final(), 'a final goal status', timeout)
        with self.cond:
            return final()[0]

    def wait_state(self, mark, state, goal_id=None, timeout=WAIT):
        """Return the first status of ``state`` after ``mark`` (of ``goal_id``, if given)."""
        def found():
            return [s for s in self.statuses[mark:] if conv.status_values(s)['state'] == state
                    and goal_id in (None, conv.status_values(s)['goal_id'])]
        with self.cond:
            if not self.cond.wait_for(found, timeout):
                seen = [(conv.status_values(s)['goal_id'], conv.status_values(s)['state'],
                         s.message) for s in self.statuses[mark:]]
                pytest.fail(f'no {state!r} status within {timeout} s; seen: {seen}')
            return found()[0]

    def wait_log(self, words, mark=0, timeout=WAIT):
        """Return the first node log message after ``mark`` containing ``words``."""
        def found():
            return [m for m in self.logs[mark:] if words in m.msg]
        self.wait(lambda: found(), f'a log message containing {words!r}', timeout)
        with self.cond:
            return found()[0]

    def wait_ready(self):
        """Wait until the planner node is on the graph with its compiled kernels loaded."""
        self.wait(lambda: self.goal.get_subscription_count() > 0
                  and self.node.count_publishers(f'{NODE}/status') > 0,
                  'the planner node to appear on the graph')
        self.wait_log('ready')
        self.wait_log('compiled kernels ready', timeout=KERNEL_WAIT)

    def call(self, client, request):
        """Call a service and wait for the response."""
        assert client.wait_for_service(timeout_sec=WAIT), f'{client.srv_name} not available'
        future = client.call_async(request)
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        assert done.wait(WAIT), f'{client.srv_name} did not answer'
        return future.result()

    def set_parameter(self, name, value):
        """Set one parameter of the node; returns its SetParametersResult."""
        if isinstance(value, float):
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
        else:
            raise TypeError(value)
        response = self.call(self.set_client, SetParameters.Request(
            parameters=[ParameterMsg(name=name, value=pv)]))
        return response.results[0]

    def get_double(self, name):
        """Return a double parameter of the node."""
        response = self.call(self.get_client, GetParameters.Request(names=[name]))
        return response.values[0].double_value


def cloud_msg(points, frame_id='camera_link', fields='xyz'):
    """Return an unorganized float32 PointCloud2 (16-byte points) with the named fields."""
    records = np.zeros((len(points), 4), np.float32)
    records[:, :3] = points
    msg = PointCloud2()
    msg.header.frame_id = frame_id
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField(name=name, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, name in enumerate(fields)]
    msg.point_step, msg.row_step = 16, 16 * len(points)
    msg.is_dense = True
    msg.data = records.tobytes()
    return msg
