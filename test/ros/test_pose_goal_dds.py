# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Pose and named goals end to end over real Fast DDS: the installed node and emulator.

The colcon-installed ``planner_node`` runs the Panda (config/panda.yaml, example-robot-data's
URDF and SRDF) as its own process; the installed ``jtc_emulator`` is the robot, another
process. The test process publishes the demo scene's obstacles and the goals on
``~/pose_goal`` and ``~/named_goal`` and checks what the node and the arm do. The tests run in
order against one node process, each from where the last left the arm.
"""

import math
from pathlib import Path
import shlex

from geometry_msgs.msg import PoseStamped
import numpy as np
import pytest
import rclpy
from std_msgs.msg import String
from visualization_msgs.msg import Marker

from conftest import PANDA_SHARE, PANDA_URDF
from robustness_support import check_trajectory
from ros_test_support import (Client, clean_env, colcon_workspace, compile_installed_kernels,
                              installed, installed_share, isolated_domain, REPO_ROOT,
                              start_installed, WAIT)
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.demo import pose_target, POSE_POSITIONS
from workspace_pf_planner.execution.interpolation import KinematicState
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.planning.pose_goal import matrix_quaternion, PoseGoal
from workspace_pf_planner.processes import stop_process
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.visualization import obstacles_to_marker_array
from workspace_pf_planner.scene import load_scene, resolve_problem

# Over DDS against a colcon-built install, with the Panda: seconds per test.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]
PANDA_SRDF = str(Path(PANDA_SHARE, 'example-robot-data', 'robots', 'panda_description', 'srdf',
                      'panda.srdf'))
SRDF_DEFAULT = [0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398]
TOOL = 'panda_hand_tcp'
POSITION_TOLERANCE = 1e-3  # [m], the node's default
ORIENTATION_TOLERANCE = 0.01  # [rad], the node's default
EXECUTION_TOLERANCE = 0.01  # execution_goal_tolerance's default [rad]
PLAN_WAIT = 60.0  # a pose plan under load, with its escapes [s]


@pytest.fixture(scope='module')
def dds_domain():
    """An isolated DDS domain on loopback for this module."""
    with isolated_domain() as domain:
        yield domain


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build the repository once with colcon into a temporary workspace, kernels compiled."""
    ws = colcon_workspace(tmp_path_factory.mktemp('colcon_ws'))
    compile_installed_kernels(ws)
    return ws


@pytest.fixture(scope='module')
def problem():
    """The demo's Panda scene (config/panda_scene.yaml) resolved on its model."""
    scene = load_scene(str(REPO_ROOT / 'config' / 'panda_scene.yaml'))
    model = RobotModel.from_urdf_file(PANDA_URDF, [PANDA_SHARE])
    return resolve_problem(scene, model)


@pytest.fixture(scope='module')
def node_process(workspace, dds_domain, problem):
    """The installed planner_node with the installed panda.yaml, the Panda's URDF and SRDF."""
    log = open(workspace / 'planner_node.log', 'w')
    proc = start_installed(workspace, [
        installed(workspace, 'planner_node'), '--ros-args',
        '--params-file', installed_share(workspace) / 'config' / 'panda.yaml',
        '-p', f'urdf_path:={PANDA_URDF}', '-p', f'srdf_path:={PANDA_SRDF}',
        '-p', f'package_paths:={[PANDA_SHARE]}', '-p', 'time_limit:=8.0',
        '-p', 'velocity_scaling:=1.0', '-p', 'joint_state_timeout:=2.0'], stdout=log)
    yield proc
    stop_process(proc)
    log.close()


@pytest.fixture(scope='module')
def client(workspace, node_process, dds_domain, problem):
    """The test's node; the installed jtc_emulator at rest at the scene's start."""
    def emulator(names, values):
        command = ' '.join(shlex.quote(str(a)) for a in [
            installed(workspace, 'jtc_emulator'), '--ros-args',
            '-p', f'joints:={names!r}'.replace("'", '"'),
            '-p', f'initial_positions:={values!r}', '-p', 'state_rate:=100.0'])
        setup = shlex.quote(str(workspace / 'install' / 'setup.bash'))
        return ['bash', '-c', f'source {setup} && exec {command}'], clean_env()

    context = rclpy.Context()
    rclpy.init(context=context)
    c = Client(context, emulator)
    c.wait_ready()
    model = problem.model
    c.start_robot(dict(zip(model.joint_names, problem.start)))
    c.scene_markers = obstacles_to_marker_array(problem.obstacles, model.root_link, ns='scene')
    c.wait(lambda: c.obstacles.get_subscription_count() > 0, 'obstacles matched')
    c.wait_ticks(10)
    yield c
    c.close()
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope='module')
def world(problem):
    """The scene's collision world, to check the executed motions."""
    return CollisionWorld(RobotGeometry(problem.model), problem.obstacles)


def _alive(node_process):
    assert node_process.poll() is None, f'planner_node exited with {node_process.returncode}'


def _arm(client, model):
    """Return the arm's joint positions (n,) as of now, in the model's joint order."""
    state = client.fresh_state()
    positions = dict(zip(state.name, state.position))
    return np.array([positions[n] for n in model.joint_names])


def _tool(model, q):
    return model.link_pose_array(np.asarray(q, float))[model.link_index(TOOL)]


def _pose_msg(T, frame=''):
    stamped = PoseStamped(pose=conv.matrix_to_pose(T))
    stamped.header.frame_id = frame
    return stamped


def _execute(client, mark, timeout=PLAN_WAIT):
    """Wait for the goal sent after ``mark`` to be reached and executed; return statuses."""
    reached = client.final_status(mark, timeout)
    goal_id = conv.status_values(reached)['goal_id']
    assert conv.status_values(reached)['state'] == 'reached', reached.message
    duration = float(conv.status_values(reached)['duration'])
    done = client.wait_state(mark, 'succeeded', goal_id, WAIT + duration)
    assert 'at rest within the goal tolerance' in done.message
    return goal_id, reached


def _check_pose_reached(client, model, mark, T_target, world=None):
    """Run the pose goal sent after ``mark`` to success; check the arm's pose by FK."""
    start = _arm(client, model)
    with client.cond:
        before = len(client.trajectories)
    _, reached = _execute(client, mark)
    values = conv.status_values(reached)
    assert float(values['goal_position_error']) <= POSITION_TOLERANCE
    assert float(values['goal_orientation_error']) <= ORIENTATION_TOLERANCE
    goal = PoseGoal(tuple(T_target[:3, 3]), tuple(matrix_quaternion(T_target[:3, :3])))
    position, angle = goal.errors(_tool(model, _arm(client, model)))
    assert position <= POSITION_TOLERANCE + 1e-4, position
    assert angle <= ORIENTATION_TOLERANCE + 1e-3, angle
    if world is not None:
        with client.cond:
            msg = client.trajectories[before]
        check_trajectory(msg, world, model, start=KinematicState.at_rest(start))
    with client.cond:
        assert client.refusals == []


def test_pose_goal_is_planned_executed_and_succeeds(client, node_process, problem, world):
    """Show the demo's pose past the post, frame empty, is reached, executed, within 1 mm."""
    model = problem.model
    target = pose_target(model, REPO_ROOT / 'config' / 'panda.yaml', problem.goal,
                         POSE_POSITIONS['panda'])
    assert target.link == TOOL
    mark = client.send(client.pose_goal, target.message(''))
    _check_pose_reached(client, model, mark, target.T_world_link, world)
    _alive(node_process)


def test_pose_goal_in_the_planning_frame(client, node_process, problem):
    """Show a pose in frame panda_link0 (the planning frame) goes back to the start's pose."""
    model = problem.model
    T = _tool(model, problem.start)
    mark = client.send(client.pose_goal, _pose_msg(T, model.root_link))
    _check_pose_reached(client, model, mark, T)
    _alive(node_process)


def test_pose_goal_in_a_link_frame_is_taken_at_the_current_state(
        client, node_process, problem):
    """Show a pose in the tool's own frame: 5 cm along its z, 0.3 rad about it, from now."""
    model = problem.model
    T_now = _tool(model, _arm(client, model))
    c, s = math.cos(0.15), math.sin(0.15)
    T_local = pose_matrix((0.0, 0.0, 0.05), (0.0, 0.0, s, c))
    mark = client.send(client.pose_goal, _pose_msg(T_local, TOOL))
    _check_pose_reached(client, model, mark, T_now @ T_local)
    _alive(node_process)


def test_named_goal_plans_to_the_srdf_group_state(client, node_process, problem):
    """Show ~/named_goal 'default' (the Panda SRDF's group_state) is reached and executed.

    The scene's shelf touches the arm there: it is taken away (a DELETEALL, then the table
    and the post again), for this test and the next ones.
    """
    model = problem.model
    kept = [o for o in problem.obstacles if o.name != 'shelf']
    assert len(kept) == len(problem.obstacles) - 1
    markers = obstacles_to_marker_array(kept, model.root_link, ns='scene')
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = model.root_link
    markers.markers.insert(0, clear)
    client.scene_markers = markers
    client.wait_ticks(10)
    mark = client.send(client.named_goal, String(data='default'))
    _execute(client, mark)
    np.testing.assert_allclose(_arm(client, problem.model), SRDF_DEFAULT,
                               atol=EXECUTION_TOLERANCE)
    _alive(node_process)


def test_unknown_named_goal_is_refused_with_the_known_ones(client, node_process):
    """Show an unknown name is refused, listing the SRDF's names; the node runs on."""
    with client.cond:
        before = len(client.trajectories)
    status = client.final_status(client.send(client.named_goal, String(data='home')))
    values = conv.status_values(status)
    assert values['state'] == 'rejected' and values['status'] == 'invalid_input'
    assert "unknown named goal 'home'; known: default" in status.message
    with client.cond:
        assert len(client.trajectories) == before
    _alive(node_process)


def test_pose_outside_the_reach_is_said_before_planning(client, node_process, problem):
    """Show a pose 3 m away, sent while the arm moves, is refused before any plan.

    It is refused as goal_unreachable with the reach in words, is never planned, and the
    goal the arm follows runs on to success: no stop, no pre-emption, one trajectory.
    """
    model = problem.model
    target = pose_target(model, REPO_ROOT / 'config' / 'panda.yaml', problem.goal,
                         POSE_POSITIONS['panda'])
    with client.cond:
        before = len(client.trajectories)
    mark = client.send(client.pose_goal, target.message(''))
    running = client.goal_id(mark)
    client.wait_state(mark, 'executing', running, PLAN_WAIT)
    far = client.send(client.pose_goal, _pose_msg(pose_matrix((3.0, 0.0, 0.5))))
    status = client.final_status(far)
    values = conv.status_values(status)
    assert values['state'] == 'rejected' and values['status'] == 'goal_unreachable', \
        status.message
    assert 'outside the arm\'s reach' in status.message and '3.005 m' in status.message
    _check_pose_reached(client, model, mark, target.T_world_link)
    with client.cond:
        words = [(conv.status_values(s)['goal_id'], conv.status_values(s)['state'])
                 for s in client.statuses[far:]]
        assert len(client.trajectories) == before + 1
    assert (values['goal_id'], 'planning') not in words
    assert (running, 'preempted') not in words
    _alive(node_process)


def test_pose_goal_while_the_arm_moves_brakes_it_first(client, node_process, problem):
    """Show a pose goal during a pose goal's execution stops the arm, then goes on from there.

    The running execution is pre-empted; the stop is one point at rest, published while
    the arm moved; the new trajectory starts at the stop point once the brake ends; the arm
    reaches the new pose, its joint states never jumping, nothing refused.
    """
    model = problem.model
    assert client.set_parameter('velocity_scaling', 0.3).successful
    try:
        target = pose_target(model, REPO_ROOT / 'config' / 'panda.yaml', problem.goal,
                             POSE_POSITIONS['panda'])
        T_back = _tool(model, problem.start)
        with client.cond:
            count = len(client.trajectories)
            states_from = len(client.robot_states)
        mark = client.send(client.pose_goal, _pose_msg(T_back))
        first = client.goal_id(mark)
        client.wait_state(mark, 'executing', first, PLAN_WAIT)
        client.wait_ticks(10)
        moving = client.fresh_state()
        assert np.abs(moving.velocity).max() > 1e-3, 'the arm moves when the new goal comes'
        second_mark = client.send(client.pose_goal, target.message(''))
        second = client.goal_id(second_mark)
        preempted = client.wait_state(mark, 'preempted', first, PLAN_WAIT)
        assert f'execution stopped along its motion for goal {second}' in preempted.message
        _check_pose_reached(client, model, second_mark, target.T_world_link)
    finally:
        assert client.set_parameter('velocity_scaling', 1.0).successful
    with client.cond:
        stop, new = client.trajectories[count + 1], client.trajectories[count + 2]
        states = client.robot_states[states_from:]
    # The stop: points of the motion's path ending at rest.
    assert list(stop.points[-1].velocities) == [0.0] * model.dof
    assert list(stop.points[-1].accelerations) == [0.0] * model.dof
    # Behind the brake (when it still ran), the plan begins with the brake's last points.
    brake = np.array([p.positions for p in stop.points])
    first = np.abs(brake - np.array(new.points[0].positions)).max(axis=1)
    if first.min() <= 1e-12:
        ahead = brake[int(np.argmin(first)):]
        np.testing.assert_allclose([p.positions for p in new.points[:len(ahead)]], ahead)
    # The arm as its joint states say: never faster than the URDF limits between states.
    t = np.array([s.header.stamp.sec + s.header.stamp.nanosec * 1e-9 for s in states])
    q = np.array([[dict(zip(s.name, s.position))[n] for n in model.joint_names]
                  for s in states])
    # A state holds the command sampled a cycle after the state before it: a late cycle
    # shows its motion in the next interval, so a step may span this interval and the last.
    dt = np.diff(t)[:, None]
    span = dt + np.vstack([dt[:1], dt[:-1]])
    assert np.all(np.abs(np.diff(q, axis=0)) <= model.velocity_limits * (span + 0.011) + 1e-9), \
        'the arm jumps'
    _alive(node_process)
