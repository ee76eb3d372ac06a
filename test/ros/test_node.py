# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""End to end over real Fast DDS: the colcon-installed planner_node as its own process.

The test process plays the robot (robot_description, and an emulated joint_trajectory_controller
that executes the trajectories and publishes joint_states), the obstacle publisher and the goal
sender, and checks what the node publishes. The tests of this module run in
order against one node process: the first ones see it before it has a robot or a state.
"""

import time

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
import pytest
import rclpy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import Marker

from ros_test_support import (Client, colcon_workspace, compile_installed_kernels, installed,
                              installed_share, isolated_domain, REPO_ROOT, start_installed,
                              WAIT)
from workspace_pf_planner.execution.interpolation import KinematicState
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.visualization import obstacles_to_marker_array
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.processes import stop_process
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.scene import load_scene

START = {'joint1': 0.0, 'joint2': 0.0}
GOAL = {'joint1': 1.6, 'joint2': -0.6}
MISSING_SRDF = '/nonexistent/two_link.srdf'

# Over DDS against a colcon-built install; each test waits seconds for the node.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]


@pytest.fixture(scope='module')
def dds_domain():
    """An isolated DDS domain on loopback for this module."""
    with isolated_domain() as domain:
        yield domain


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build the repository once with colcon into a temporary workspace, kernels compiled.

    The node then starts in seconds: a cold compile on a loaded machine outlasts the wait.
    """
    ws = colcon_workspace(tmp_path_factory.mktemp('colcon_ws'))
    compile_installed_kernels(ws)
    return ws


@pytest.fixture(scope='module')
def node_process(workspace, dds_domain):
    """The installed planner_node with the two-link parameter file, logging to a file.

    Its srdf_path names no file: the node must say so and run on.
    """
    params = installed_share(workspace) / 'config' / 'two_link.yaml'
    log = open(workspace / 'planner_node.log', 'w')
    proc = start_installed(workspace, [
        installed(workspace, 'planner_node'), '--ros-args', '--params-file', params,
        '-p', 'joint_state_timeout:=2.0', '-p', f'srdf_path:={MISSING_SRDF}'], stdout=log)
    yield proc
    stop_process(proc)
    log.close()


@pytest.fixture(scope='module')
def client(node_process, dds_domain):
    """The test's node, spinning in a thread, connected to the planner node."""
    context = rclpy.Context()
    rclpy.init(context=context)
    c = Client(context)
    c.wait_ready()
    yield c
    c.close()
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
    return client.wait_state(mark, state, timeout=timeout)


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
    final = client.fresh_state()
    with client.cond:
        assert client.refusals == []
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
