# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""End to end over real Fast DDS: the colcon-installed planner_node as its own process.

The test process plays the robot (robot_description, and an emulated joint_trajectory_controller
that executes the trajectories and publishes joint_states), the obstacle publisher and the goal
sender, and checks what the node publishes. The tests of this module run in
order against one node process: the first ones see it before it has a robot or a state.
"""

import os
from pathlib import Path
import shlex
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
from rcl_interfaces.msg import Log, Parameter as ParameterMsg, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from workspace_pf_planner.execution.interpolation import KinematicState
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.visualization import obstacles_to_marker_array
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.processes import stop_process
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.scene import load_scene

REPO_ROOT = Path(__file__).resolve().parents[2]
PACKAGE = 'workspace_pf_planner'
NODE = '/workspace_pf_planner'
VENV_BIN = Path(sys.executable).parent
BUILD_TIMEOUT = 600  # [s]
WAIT = 20.0  # longest wait for one expected message [s]; discovery can take seconds
KERNEL_WAIT = 180.0
ROBOT_DISCOVERY = 3.0  # time for the planner node to take a new robot process's states [s]
START = {'joint1': 0.0, 'joint2': 0.0}
GOAL = {'joint1': 1.6, 'joint2': -0.6}
MISSING_SRDF = '/nonexistent/two_link.srdf'

# Over DDS against a colcon-built install; each test waits seconds for the node.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]


def _clean_env():
    """The venv first on PATH; no source-tree PYTHONPATH; this module's DDS domain."""
    env = dict(os.environ)
    env['PATH'] = str(VENV_BIN) + os.pathsep + env.get('PATH', '')
    for name in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH'):
        env.pop(name, None)
    return env


@pytest.fixture(scope='module')
def dds_domain():
    """An isolated DDS domain on loopback for this module (101..200, from the pid)."""
    saved = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ['ROS_DOMAIN_ID'] = str(101 + os.getpid() % 100)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    yield int(os.environ['ROS_DOMAIN_ID'])
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build the repository once with colcon into a temporary workspace."""
    ws = tmp_path_factory.mktemp('colcon_ws')
    proc = subprocess.run(
        [str(VENV_BIN / 'colcon'), '--log-base', str(ws / 'log'), 'build',
         '--base-paths', str(REPO_ROOT), '--build-base', str(ws / 'build'),
         '--install-base', str(ws / 'install')],
        cwd=ws, env=_clean_env(), capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert proc.returncode == 0, f'colcon build failed:\n{proc.stdout}\n{proc.stderr}'
    return ws


@pytest.fixture(scope='module')
def node_process(workspace, dds_domain):
    """The installed planner_node with the two-link parameter file, logging to a file.

    Its srdf_path names no file: the node must say so and run on.
    """
    prefix = workspace / 'install' / PACKAGE
    exe = prefix / 'lib' / PACKAGE / 'planner_node'
    params = prefix / 'share' / PACKAGE / 'config' / 'two_link.yaml'
    command = ' '.join(shlex.quote(str(a)) for a in (
        exe, '--ros-args', '--params-file', params, '-p', 'joint_state_timeout:=2.0',
        '-p', f'srdf_path:={MISSING_SRDF}'))
    setup = shlex.quote(str(workspace / 'install' / 'setup.bash'))
    log = open(workspace / 'planner_node.log', 'w')
    env = _clean_env()
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '1'
    proc = subprocess.Popen(['bash', '-c', f'source {setup} && exec {command}'], cwd=workspace,
                            env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    yield proc
    stop_process(proc)
    log.close()


class Client:
    """The test's side of the graph: publishers, collected messages and waits."""

    def __init__(self, context):
        self.node = rclpy.create_node('planner_node_test', context=context)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        rosout = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
        n = self.node
        self.description = n.create_publisher(String, 'robot_description', latched)
        self.semantic = n.create_publisher(String, 'robot_description_semantic', latched)
        self.joint_states = n.create_publisher(JointState, 'joint_states', 10)
        self.obstacles = n.create_publisher(MarkerArray, 'obstacles', 10)
        self.obstacle = n.create_publisher(Marker, 'obstacle', 10)
        self.goal = n.create_publisher(JointState, f'{NODE}/goal', 10)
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
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(n)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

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
        values = [float(positions[n]) for n in names]
        self.robot = subprocess.Popen(
            [sys.executable, '-m', 'workspace_pf_planner.emulator.jtc_node', '--ros-args',
             '-p', f'joints:={names!r}'.replace("'", '"'),
             '-p', f'initial_positions:={values!r}', '-p', 'state_rate:=100.0'],
            cwd=REPO_ROOT, env=dict(os.environ, PYTHONPATH=str(REPO_ROOT)),
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        self.wait(lambda: len(self.robot_states) > 0, 'the emulated controller\'s joint states')
        # The planner node discovers the new process too, which may take it a few seconds.
        time.sleep(ROBOT_DISCOVERY)

    def stop_robot(self):
        """Stop the emulated controller: no joint states any more."""
        if self.robot is not None:
            stop_process(self.robot)
            self.robot = None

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

    def send_goal(self, positions, names=None):
        """Publish a goal; returns the number of status messages seen before it."""
        with self.cond:
            mark = len(self.statuses)
        names = list(positions) if names is None else names
        self.goal.publish(JointState(name=names, position=list(positions.values())))
        return mark

    def final_status(self, mark):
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
        self.wait(lambda: final(), 'a final goal status')
        with self.cond:
            return final()[0]

    def wait_log(self, words, mark=0, timeout=WAIT):
        """The first node log message after ``mark`` containing ``words``."""
        def found():
            return [m for m in self.logs[mark:] if words in m.msg]
        self.wait(lambda: found(), f'a log message containing {words!r}', timeout)
        with self.cond:
            return found()[0]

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
        """A double parameter of the node."""
        response = self.call(self.get_client, GetParameters.Request(names=[name]))
        return response.values[0].double_value


@pytest.fixture(scope='module')
def client(node_process, dds_domain):
    """The test's node, spinning in a thread, connected to the planner node."""
    context = rclpy.Context()
    rclpy.init(context=context)
    c = Client(context)
    c.wait(lambda: c.goal.get_subscription_count() > 0
           and c.node.count_publishers(f'{NODE}/status') > 0,
           'the planner node to appear on the graph')
    c.wait_log('ready')
    # A fresh install compiles the kernels at the node's first start (about 10-20 s).
    c.wait_log('compiled kernels ready', timeout=KERNEL_WAIT)
    yield c
    c.stop_robot()
    c.executor.shutdown()
    c.node.destroy_node()
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope='module')
def scene():
    """The two-link scene, its model and parameters."""
    scene = load_scene(str(REPO_ROOT / 'config' / 'two_link_scene.yaml'))
    model = RobotModel.from_urdf_file(scene.urdf_path)
    params = PlannerParameters.from_yaml(str(REPO_ROOT / 'config' / 'two_link.yaml'))
    return scene, model, params


def _alive(node_process):
    assert node_process.poll() is None, f'planner_node exited with {node_process.returncode}'


def test_goal_before_robot_model_is_refused(client, node_process):
    """Show a goal before any robot description is answered with the reason."""
    status = client.final_status(client.send_goal(GOAL))
    values = conv.status_values(status)
    assert values['state'] == 'rejected' and values['status'] == 'no_robot_model'
    assert 'robot description' in status.message
    assert status.level == DiagnosticStatus.ERROR
    _alive(node_process)


def test_goal_before_joint_state_is_refused(client, node_process):
    """Show that after the robot description, a goal without a joint state is refused."""
    urdf = (REPO_ROOT / 'config' / 'two_link.urdf').read_text()
    client.description.publish(String(data=urdf))
    client.wait_log("robot 'two_link' from topic")
    status = client.final_status(client.send_goal(GOAL))
    assert conv.status_values(status)['status'] == 'no_joint_state'
    assert 'joint state' in status.message
    _alive(node_process)


def test_unreadable_srdf_path_is_logged(client, node_process):
    """Show an srdf_path that names no file is reported with the path and the fallback."""
    log = client.wait_log('cannot read srdf_path')
    assert MISSING_SRDF in log.msg and 'sampled' in log.msg
    _alive(node_process)


def test_robot_geometry_is_built_before_the_first_goal(client, node_process):
    """Show the node builds its planning geometry from the first joint state, not at a goal.

    The first goal then plans at once instead of first sampling the self-collision pairs.
    """
    with client.cond:
        mark = len(client.logs)
        goals = len(client.statuses)
    client.start_robot(START)
    log = client.wait_log('robot geometry for planned joints', mark)
    assert "['joint1', 'joint2']" in log.msg and 'self-collision link pairs' in log.msg
    with client.cond:
        assert len(client.statuses) == goals, 'no goal was sent meanwhile'
    _alive(node_process)


def test_srdf_disables_self_collision_pairs_and_a_bad_one_is_refused(client, node_process):
    """Show an SRDF on robot_description_semantic takes its pairs out, as MoveIt's does.

    Of the two-link arm's two checked pairs the SRDF disables one (and names a link the arm
    lacks, which is reported); a malformed SRDF is refused with the reason and every pair is
    checked again.
    """
    with client.cond:
        mark = len(client.logs)
    client.semantic.publish(String(data=(
        '<robot name="two_link">'
        '<disable_collisions link1="base_link" link2="link2" reason="Never"/>'
        '<disable_collisions link1="gripper" link2="link1" reason="Never"/></robot>')))
    log = client.wait_log('disabled by the SRDF', mark)
    assert '1 self-collision link pairs checked (2 disabled by the SRDF)' in log.msg
    client.wait_log("links the robot does not have: ['gripper']", mark)
    with client.cond:
        mark = len(client.logs)
    client.semantic.publish(String(data='<robot name="two_link"'))
    error = client.wait_log('cannot be used', mark)
    assert 'robot_description_semantic' in error.msg and 'sampling alone' in error.msg
    log = client.wait_log('disabled by the SRDF', mark)
    assert '2 self-collision link pairs checked (0 disabled by the SRDF)' in log.msg
    _alive(node_process)


def _check_trajectory(msg, model, scene, params, velocity_scaling=1.0, start=START, goal=GOAL):
    """Check the motion a controller at rest at ``start`` makes of ``msg``; return its duration."""
    names = list(msg.joint_names)
    assert names == ['joint1', 'joint2']
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 0), 'stamp 0: start now'
    trajectory = conv.msg_to_trajectory(msg)
    times = trajectory.times
    assert times[0] > 0.0 and np.all(np.diff(times) > 0), 'times must strictly increase'
    assert trajectory.degree == 5, 'positions, velocities and accelerations'
    assert np.linalg.norm(trajectory.positions[-1] - [goal[n] for n in names]) <= \
        params.goal_tolerance
    np.testing.assert_allclose(trajectory.velocities[-1], 0.0, atol=1e-12)
    # The controller's quintics from the start at rest, densely.
    dense = np.linspace(0.0, times[-1], int(times[-1] / 0.002) + 2)
    q, v, _ = trajectory.sample_many(dense, KinematicState.at_rest([start[n] for n in names]))
    limit = model.velocity_limits * velocity_scaling
    assert np.all(np.abs(v) <= limit * 1.001), 'velocities beyond the limits'
    assert np.abs(np.diff(q, axis=0)).max() <= 0.01
    world = CollisionWorld(RobotGeometry(model), scene.obstacles)
    assert not any(world.in_collision(c) for c in q), 'the executed motion collides'
    return times[-1]


def _wait_state(client, mark, state, timeout=WAIT):
    """Return the first status of ``state`` after ``mark``."""
    def found():
        return [s for s in client.statuses[mark:] if conv.status_values(s)['state'] == state]
    with client.cond:
        if not client.cond.wait_for(found, timeout):
            seen = [(conv.status_values(s)['goal_id'], conv.status_values(s)['state'],
                     s.message) for s in client.statuses[mark:]]
            pytest.fail(f'no {state!r} status within {timeout} s; seen: {seen}')
    with client.cond:
        return found()[0]


def test_goal_is_planned_and_reached(client, node_process, scene):
    """Show a verified trajectory from the current state to the goal and a reached status."""
    scene_, model, params = scene
    client.start_robot(START)
    client.scene_markers = obstacles_to_marker_array(scene_.obstacles, 'base_link')
    client.wait(lambda: client.obstacles.get_subscription_count() > 0, 'obstacles matched')
    client.wait_ticks(10)
    before = len(client.trajectories)
    mark = client.send_goal(GOAL)
    status = client.final_status(mark)
    values = conv.status_values(status)
    assert values['state'] == 'reached', status.message
    assert status.level == DiagnosticStatus.OK
    # The two-link scene's straight joint-space motion is free: no descent is needed.
    assert int(values['iterations']) == 0 and 'straight joint-space motion' in status.message
    assert float(values['planning_time']) > 0
    assert float(values['min_clearance']) > 0
    accepted = [s for s in client.statuses[mark:]
                if conv.status_values(s)['state'] == 'accepted']
    assert accepted and '2 obstacles' in accepted[0].message
    client.wait(lambda: len(client.trajectories) > before, 'the trajectory')
    duration = _check_trajectory(client.trajectories[-1], model, scene_, params)
    assert duration == pytest.approx(float(values['duration']), abs=1e-6)
    assert values['trajectory_stamp'] == '0.000000000' and float(values['published_at']) > 0
    # The emulated controller takes it and the arm arrives: executing, then succeeded.
    assert conv.status_values(_wait_state(client, mark, 'executing'))['goal_id'] == \
        values['goal_id']
    done = _wait_state(client, mark, 'succeeded', timeout=WAIT + duration)
    assert 'at rest within the goal tolerance' in done.message
    with client.cond:
        assert client.refusals == []
        final = client.robot_states[-1]
    np.testing.assert_allclose(final.position, [GOAL[n] for n in final.name],
                               atol=params.goal_tolerance)
    _alive(node_process)


def test_velocity_scaling_parameter_changes_the_next_plan(client, node_process, scene):
    """Show that halving velocity_scaling through set_parameters makes the motion longer.

    The arm, at GOAL after the last test, goes back to START, then out again at half speed.
    """
    scene_, model, params = scene
    before = len(client.trajectories)
    mark = client.send_goal(START)
    assert conv.status_values(client.final_status(mark))['state'] == 'reached'
    client.wait(lambda: len(client.trajectories) > before, 'the first trajectory')
    fast = _check_trajectory(client.trajectories[-1], model, scene_, params, start=GOAL,
                             goal=START)
    _wait_state(client, mark, 'succeeded', timeout=WAIT + fast)
    result = client.set_parameter('velocity_scaling', 0.5)
    assert result.successful, result.reason
    assert client.get_double('velocity_scaling') == 0.5
    before = len(client.trajectories)
    mark = client.send_goal(GOAL)
    status = client.final_status(mark)
    assert conv.status_values(status)['state'] == 'reached', status.message
    client.wait(lambda: len(client.trajectories) > before, 'the slower trajectory')
    slow = _check_trajectory(client.trajectories[-1], model, scene_, params, 0.5)
    assert slow > 1.3 * fast, (fast, slow)
    _wait_state(client, mark, 'succeeded', timeout=WAIT + slow)
    assert client.set_parameter('velocity_scaling', 1.0).successful


def test_invalid_parameter_is_refused_with_a_reason(client, node_process):
    """Show that a negative influence_distance is refused with a reason and changes nothing."""
    result = client.set_parameter('influence_distance', -0.1)
    assert not result.successful and result.reason
    assert client.get_double('influence_distance') == pytest.approx(0.3)
    _alive(node_process)


@pytest.mark.parametrize('names, positions, words', [
    (['joint1', 'joint2'], [0.1], 'names but'),
    (['joint1', 'joint2'], [float('nan'), 0.0], 'non-finite'),
])
def test_bad_joint_states_are_logged(client, node_process, names, positions, words):
    """Show that malformed joint states are refused and logged, and the node keeps going."""
    mark = len(client.logs)
    client.joint_states.publish(JointState(name=names, position=positions))
    assert 'joint_states refused' in client.wait_log(words, mark).msg
    _alive(node_process)


@pytest.mark.parametrize('names, positions, status_word, words', [
    (['joint1', 'joint2', 'wrist'], [1.6, -0.6, 0.0], 'invalid_input', 'unknown joints'),
    (['joint1'], [1.6], 'invalid_input', 'no position'),
    (['joint1', 'joint2'], [1.6], 'invalid_input', 'names but'),
    (['joint1', 'joint2'], [float('nan'), 0.0], 'invalid_input', 'non-finite'),
    (['joint1', 'joint2'], [9.0, 0.0], 'goal_out_of_limits', 'limits'),
])
def test_bad_goals_are_answered_on_status(client, node_process, names, positions,
                                          status_word, words):
    """Show that each bad goal gets a status saying why, and no trajectory."""
    before = len(client.trajectories)
    status = client.final_status(client.send_goal(dict(zip(names, positions)), names))
    values = conv.status_values(status)
    assert values['state'] in ('rejected', 'failed') and values['status'] == status_word
    assert words in status.message
    assert len(client.trajectories) == before
    _alive(node_process)


def test_unsupported_marker_type_and_unknown_frame_are_logged(client, node_process):
    """Show that an ARROW marker and a marker in an unknown frame are refused by name."""
    mark = len(client.logs)
    arrow = Marker(ns='bad', id=1, type=Marker.ARROW, action=Marker.ADD)
    arrow.header.frame_id = 'base_link'
    arrow.scale.x = arrow.scale.y = arrow.scale.z = 0.1
    client.obstacle.publish(arrow)
    assert 'ARROW' in client.wait_log('not an obstacle shape', mark).msg
    lost = Marker(ns='bad', id=2, type=Marker.CUBE, action=Marker.ADD)
    lost.header.frame_id = 'camera_optical_frame'
    lost.scale.x = lost.scale.y = lost.scale.z = 0.1
    client.obstacle.publish(lost)
    client.wait_log("'camera_optical_frame'", mark)
    _alive(node_process)


def test_stale_joint_state_is_refused(client, node_process):
    """Show that a goal is refused when the newest joint state is older than the timeout."""
    client.stop_robot()
    deadline = time.monotonic() + WAIT
    while True:  # Joint states stopped: within the 2 s timeout a goal turns stale.
        status = client.final_status(client.send_goal(GOAL))
        if conv.status_values(status)['status'] == 'stale_joint_state':
            break
        assert time.monotonic() < deadline, 'goals never became stale'
        client.wait_ticks(10)
    assert 'old' in status.message
    client.start_robot(START)
    client.wait_ticks(4)


def test_node_still_answers_a_good_goal(client, node_process, scene):
    """Show that after all the bad input the node is alive and plans a good goal."""
    scene_, model, params = scene
    before = len(client.trajectories)
    status = client.final_status(client.send_goal(GOAL))
    assert conv.status_values(status)['state'] == 'reached', status.message
    client.wait(lambda: len(client.trajectories) > before, 'the trajectory')
    _check_trajectory(client.trajectories[-1], model, scene_, params)
    _alive(node_process)
