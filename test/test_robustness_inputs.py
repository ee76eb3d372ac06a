# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Generated bad input on every path into the node: no exception escapes, each cause is told.

Property-based (hypothesis, derandomized, a fixed number of examples per test) over real
messages given to the callbacks of a PlannerNode created on a real rclpy context, as the
executor would call them; and over scene and parameter files given to the core readers.
"""

import collections
import math
import re
import threading
import time

from hypothesis import example, given, HealthCheck, settings, strategies as st
import numpy as np
import pytest
import rclpy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
import trimesh
from visualization_msgs.msg import Marker, MarkerArray
from geometry_msgs.msg import Point
import yaml

from robustness_support import init_context, InProcessNode, record_counts, TWO_LINK_URDF
from robustness_support import check_trajectory, execute
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.marker_obstacles import MAX_LIST_POINTS
from workspace_pf_planner.supervisor.geometry_cache import PAIR_REUSE_TOLERANCE
from workspace_pf_planner.supervisor.rate_limited_log import LOG_INTERVAL, log_cause
from workspace_pf_planner.exceptions import PlannerError
from workspace_pf_planner.execution.interpolation import KinematicState
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.params import PARAMETERS, PlannerParameters
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.scene import load_scene

# Over DDS or a colcon build: seconds per test.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]
URDF = TWO_LINK_URDF.read_text()
JOINTS = ('joint1', 'joint2')
MESH_MAX_FILE_SIZE = 60_000  # [bytes], small so that a generated file can exceed it
MESH_MAX_TRIANGLES = 300
COUNTS = collections.Counter()  # generated inputs per test
ARM = np.zeros(2)  # where the goal tests' emulated arm is at rest [rad]


def _settings(n):
    return settings(max_examples=n, derandomize=True, deadline=None, database=None,
                    suppress_health_check=list(HealthCheck))


@pytest.fixture(scope='module', autouse=True)
def counts():
    """Write how many inputs each test generated (for ROBUSTNESS.md), at the end."""
    yield COUNTS
    record_counts('test_robustness_inputs', dict(COUNTS))


@pytest.fixture(scope='module')
def context():
    """A real rclpy context on this module's loopback domain."""
    context = init_context()
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope='module')
def meshes(tmp_path_factory):
    """Mesh files of every kind a marker may name: good, oversized, garbage, outside."""
    root = tmp_path_factory.mktemp('meshes')
    allowed, outside = root / 'allowed', root / 'outside'
    allowed.mkdir()
    outside.mkdir()
    trimesh.creation.box((0.1, 0.1, 0.1)).export(allowed / 'box.stl')
    trimesh.creation.icosphere(subdivisions=2).export(allowed / 'dense.stl')  # 320 triangles
    (allowed / 'big.stl').write_bytes(b'\0' * (MESH_MAX_FILE_SIZE + 1))
    (allowed / 'garbage.stl').write_bytes(b'solid nonsense\nfacet 1 2 3\n')
    (allowed / 'empty.stl').write_bytes(b'')
    trimesh.creation.box((0.1, 0.1, 0.1)).export(outside / 'box.stl')
    (allowed / 'escape.stl').symlink_to(outside / 'box.stl')
    pkg = root / 'pkg_share' / 'obstacle_meshes'
    pkg.mkdir(parents=True)
    trimesh.creation.box((0.2, 0.2, 0.2)).export(pkg / 'crate.stl')
    files = ('box.stl', 'dense.stl', 'big.stl', 'garbage.stl', 'empty.stl', 'escape.stl',
             'missing.stl')
    uris = ['file://' + str(allowed / n) for n in files]
    uris += ['file://' + str(outside / 'box.stl'), 'package://obstacle_meshes/crate.stl',
             'package://obstacle_meshes/../obstacle_meshes/crate.stl',
             'package://no_such_package/x.stl', 'http://example.com/box.stl',
             str(allowed / 'box.stl'), 'file:///dev/zero', 'file://', '', 'package://']
    return {'allowed': str(allowed), 'package_path': str(root / 'pkg_share'), 'uris': uris}


@pytest.fixture(scope='module')
def planner(context, meshes):
    """An in-process node with the two-link robot; goals are planned within 0.3 s."""
    node = InProcessNode(
        context, robot_description=URDF, joint_state_timeout=0.0, time_limit=0.3,
        publish_markers=False, mesh_max_file_size=MESH_MAX_FILE_SIZE,
        mesh_max_triangles=MESH_MAX_TRIANGLES,
        mesh_allowed_directories=[meshes['allowed']],
        package_paths=[meshes['package_path']])
    node.wait_idle()
    assert node.node._model is not None
    yield node
    node.destroy()


@pytest.fixture(scope='module')
def model():
    """The two-link model, read independently of the node."""
    return RobotModel.from_urdf_file(str(TWO_LINK_URDF))


@pytest.fixture(scope='module')
def geometry(model):
    """Build the test's own robot geometry once; the node's is never touched."""
    return RobotGeometry(model)


def _causes_logged_once(log, prefix, interval=LOG_INTERVAL, elapsed=None):
    """Assert each cause of the recorded messages was logged at most once per interval."""
    with log.lock:
        records = [m for _, m in log.records if m.startswith(prefix)]
    per_cause = collections.Counter(log_cause('', re.sub(r' \(\d+ more like this.*', '', m))
                                    for m in records)
    allowed = 1 + (math.ceil(elapsed / interval) if elapsed else 0)
    assert all(n <= allowed for n in per_cause.values()), per_cause.most_common(3)
    return per_cause


# --- joint states -------------------------------------------------------------------------

floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from([0.0, 1.0, -1.0, float('nan'), float('inf'), 1e308]))
names = st.one_of(st.sampled_from(list(JOINTS) + ['', 'wrist', 'joint1 ', 'j\u00e9']),
                  st.text(max_size=8))


@st.composite
def joint_states(draw):
    """Joint state messages: any lengths, names, duplicates, non-finite and huge arrays."""
    if draw(st.integers(0, 19)) == 0:  # a huge array
        n = draw(st.sampled_from([conv.MAX_JOINTS + 1, 100_000]))
        return JointState(name=[f'j{i}' for i in range(n)], position=[0.0] * n)
    name = draw(st.lists(names, max_size=6))
    count = draw(st.sampled_from([len(name)] * 3 + [0, len(name) + 1, max(len(name) - 1, 0)]))
    position = draw(st.lists(floats, min_size=count, max_size=count))
    msg = JointState(name=name, position=position)
    if draw(st.booleans()):
        msg.velocity = draw(st.lists(floats, max_size=4))
    return msg


def _valid_joint_state(msg):
    names, positions = list(msg.name), list(msg.position)
    return (len(names) == len(positions) and len(names) <= conv.MAX_JOINTS
            and all(names) and len(set(names)) == len(names)
            and all(math.isfinite(p) for p in positions))


@_settings(300)
@given(msg=joint_states())
@example(msg=JointState(name=['joint1', 'joint2'], position=[0.1]))
@example(msg=JointState(name=['joint1', 'joint1'], position=[0.1, 0.2]))
@example(msg=JointState())
def test_joint_states_never_raise_and_bad_ones_change_nothing(planner, msg):
    """Show that any JointState is taken whole (robot joints only) or refused whole."""
    COUNTS['joint_states'] += 1
    node = planner.node
    with node._lock:
        before = dict(node._positions)
        refused = node._counts['joint_states_refused']
    node._on_joint_state(msg)
    with node._lock:
        after = dict(node._positions)
        refused_now = node._counts['joint_states_refused']
    if _valid_joint_state(msg):
        expected = dict(before)
        expected.update({n: p for n, p in zip(msg.name, msg.position) if n in JOINTS})
        assert after == expected and refused_now == refused
    else:
        assert after == before and refused_now == refused + 1
    assert set(after) <= set(JOINTS)


def test_joint_state_refusals_are_logged_once_per_cause(planner):
    """Show that a flood of one bad joint state logs one line, then a count after the interval."""
    log = planner.log
    start = time.monotonic()
    _causes_logged_once(log, 'joint_states refused', elapsed=time.monotonic() - start + 60)
    with log.lock:
        mark = len(log.records)
    bad = JointState(name=['joint1', 'joint2', 'joint3'], position=[0.0, 0.0])
    limiter = planner.node._log
    limiter._seen.clear()
    for _ in range(200):
        planner.node._on_joint_state(bad)
    with log.lock:
        lines = [m for _, m in log.records[mark:]]
    assert len(lines) == 1 and '3 names but 2 positions' in lines[0]
    limiter._interval = 0.0  # The next one reports how many were suppressed.
    try:
        planner.node._on_joint_state(bad)
    finally:
        limiter._interval = LOG_INTERVAL
    with log.lock:
        assert '199 more like this' in log.records[-1][1]


# --- markers ------------------------------------------------------------------------------

scales = st.one_of(st.sampled_from([0.0, -0.1, 0.05, 0.2, 1.0, float('nan'), float('inf'),
                                    1e-12, 1e300]), st.floats(-2, 2))
quaternions = st.one_of(
    st.sampled_from([(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0),
                     (0.0, 0.0, 0.0, 1e-300), (1e300, 0.0, 0.0, 1e300),
                     (float('nan'), 0.0, 0.0, 1.0), (0.0, float('inf'), 0.0, 1.0)]),
    st.tuples(*[st.floats(-2, 2)] * 4))
coordinates = st.one_of(st.floats(-3, 3), st.sampled_from([float('nan'), float('inf'), 1e300]))


@st.composite
def markers(draw, uris):
    """Markers of every type and action, with bad scales, poses, points, frames and meshes."""
    m = Marker()
    m.type = draw(st.sampled_from(list(range(-1, 13)) + [100]))
    m.action = draw(st.sampled_from([0, 1, 2, 3, 4, -1, 0, 0]))
    m.ns = draw(st.sampled_from(['', 'a', 'a/1', 'b', 'obstacles']))
    m.id = draw(st.sampled_from([0, 1, 2, -1, 2 ** 31 - 1]))
    m.header.frame_id = draw(st.sampled_from(['base_link', 'base_link', 'link1', 'tool_link',
                                              '/base_link', '', 'nowhere', 'map']))
    p = m.pose.position
    p.x, p.y, p.z = (draw(coordinates) for _ in range(3))
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = draw(quaternions)
    m.scale.x, m.scale.y, m.scale.z = (draw(scales) for _ in range(3))
    count = draw(st.sampled_from([0, 1, 2, 3, 6, 7, 30]))
    if draw(st.integers(0, 39)) == 0:
        count = MAX_LIST_POINTS + 1
    points = draw(st.lists(st.tuples(coordinates, coordinates, coordinates),
                           min_size=min(count, 30), max_size=min(count, 30)))
    points = (points * (count // max(len(points), 1) + 1))[:count] if points else []
    m.points = [Point(x=x, y=y, z=z) for x, y, z in points]
    m.mesh_resource = draw(st.sampled_from(uris))
    m.lifetime.sec = draw(st.sampled_from([0, 0, 1, 100]))
    m.lifetime.nanosec = draw(st.sampled_from([0, 1, 999_999_999]))
    return m


@pytest.fixture(scope='module')
def marker_strategy(meshes):
    """The marker strategy over this module's mesh files."""
    return markers(meshes['uris'])


@_settings(400)
@given(data=st.data())
def test_markers_never_raise_and_accepted_ones_can_be_planned_around(
        planner, geometry, marker_strategy, data):
    """Show that any Marker or MarkerArray is applied or refused, and the store stays usable."""
    COUNTS['markers'] += 1
    node = planner.node
    batch = data.draw(st.lists(marker_strategy, min_size=1, max_size=4))
    with planner.log.lock:
        mark = len(planner.log.records)
    refused = node._counts['markers_refused']
    if len(batch) == 1 and data.draw(st.booleans()):
        node._on_marker(batch[0])
    else:
        node._on_markers(MarkerArray(markers=batch))
    assert node._counts['markers_refused'] - refused <= len(batch)
    with node._lock:
        obstacles, _ = node._store.snapshot(time.monotonic(), node._resolver())
        assert len(node._store) <= 5 * 5  # one entry per (ns, id)
    # Whatever was accepted must build a world and answer a query: goals stay plannable.
    world = CollisionWorld(geometry, obstacles)
    world.in_collision(np.zeros(2))
    for obstacle in obstacles:
        assert np.all(np.isfinite(obstacle.T_world_obstacle))
    with planner.log.lock:
        for level, message in planner.log.records[mark:]:
            assert level == 'warning' and message.startswith(('obstacle:', 'obstacles:'))
    if data.draw(st.integers(0, 9)) == 0:
        node._on_markers(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))


@pytest.mark.parametrize('uri_name, words', [
    ('big.stl', 'mesh_max_file_size'), ('dense.stl', 'mesh_max_triangles'),
    ('garbage.stl', 'mesh'), ('escape.stl', 'outside the allowed directories'),
    ('missing.stl', 'no existing file'),
])
def test_bad_mesh_resources_are_refused_with_the_reason(planner, meshes, uri_name, words):
    """Show that each bounded mesh property is refused naming its limit or fault."""
    marker = Marker(ns='mesh_test', id=1, type=Marker.MESH_RESOURCE, action=Marker.ADD)
    marker.header.frame_id = 'base_link'
    marker.pose.orientation.w = 1.0
    marker.scale.x = marker.scale.y = marker.scale.z = 1.0
    marker.mesh_resource = 'file://' + meshes['allowed'] + '/' + uri_name
    planner.node._log._seen.clear()
    with planner.log.lock:
        mark = len(planner.log.records)
    planner.node._on_marker(marker)
    with planner.log.lock:
        lines = [m for _, m in planner.log.records[mark:]]
    assert len(lines) == 1 and words in lines[0], lines
    assert ('mesh_test', 1) not in planner.node._store._entries


def test_mesh_parameters_are_declared_with_ranges(planner):
    """Show the mesh bounds are declared parameters whose ranges rclpy enforces."""
    node = planner.node
    descriptor = node.describe_parameter('mesh_max_file_size')
    assert descriptor.integer_range and descriptor.integer_range[0].from_value == 1
    assert node.describe_parameter('mesh_max_triangles').integer_range
    from rclpy.parameter import Parameter
    result = node.set_parameters([Parameter('mesh_max_triangles', value=0)])[0]
    assert not result.successful
    assert node.get_parameter('mesh_max_triangles').value == MESH_MAX_TRIANGLES
    result = node.set_parameters([Parameter('mesh_allowed_directories', value=[''])])[0]
    assert not result.successful and 'directories' in result.reason


# --- goals --------------------------------------------------------------------------------

goal_values = st.one_of(st.floats(-4, 4), st.sampled_from([float('nan'), float('inf'), 9.0]))


@st.composite
def goals(draw):
    """Goals: the planned joints or not, NaN, outside limits, in collision or free."""
    kind = draw(st.sampled_from(['good', 'good', 'good', 'names', 'lengths', 'values']))
    if kind == 'names':
        name = draw(st.lists(st.sampled_from(['joint1', 'joint2', 'wrist', '', 'joint1']),
                             max_size=4))
    else:
        name = list(JOINTS)
    count = len(name) + (draw(st.sampled_from([-1, 1])) if kind == 'lengths' else 0)
    position = draw(st.lists(goal_values, min_size=max(count, 0), max_size=max(count, 0)))
    return JointState(name=name, position=position)


@pytest.fixture(scope='module')
def blocked(planner, model):
    """A box obstacle in the arm's reach (so some goals collide) and the world to check with."""
    box = Marker(ns='goal_test', id=0, type=Marker.CUBE, action=Marker.ADD)
    box.header.frame_id = 'base_link'
    box.pose.position.x, box.pose.position.y = 0.0, 1.2
    box.pose.orientation.w = 1.0
    box.scale.x, box.scale.y, box.scale.z = 0.4, 0.4, 1.0
    node = planner.node
    node._on_markers(MarkerArray(markers=[Marker(action=Marker.DELETEALL), box]))
    node._on_joint_state(JointState(name=list(JOINTS), position=[0.0, 0.0]))
    with node._lock:
        obstacles, _ = node._store.snapshot(time.monotonic(), node._resolver())
    assert len(obstacles) == 1
    return CollisionWorld(RobotGeometry(model), obstacles)


def _expected_status(msg, model, world):
    names, positions = list(msg.name), list(msg.position)
    if len(names) != len(positions) or not all(names) or len(set(names)) != len(names) \
            or not all(math.isfinite(p) for p in positions) or set(names) != set(JOINTS):
        return 'invalid_input'
    q = np.array([dict(zip(names, positions))[n] for n in JOINTS])
    if not model.within_limits(q):
        return 'goal_out_of_limits'
    if world.in_collision(q):
        return 'goal_in_collision'
    return None  # planned: reached, or a failure of the planner's own


@_settings(60)
@given(msg=goals())
@example(msg=JointState(name=['joint1', 'joint2'], position=[math.pi / 2, 0.0]))
def test_every_goal_is_answered_on_status_with_its_reason(planner, model, blocked, msg):
    """Show that every goal gets one final status with the right reason; reached ones verify."""
    COUNTS['goals'] += 1
    node = planner.node
    # The arm is where its last execution brought it (at rest; [0, 0] at first).
    here = ARM.copy()
    node._on_joint_state(JointState(name=list(JOINTS), position=here.tolist()))
    with node._lock:
        seq = node._goal_seq + 1
    published = len(planner.trajectory.messages)
    node._on_goal(msg)
    state, values, message = planner.final(seq)
    assert message and values['status']
    expected = _expected_status(msg, model, blocked)
    if expected is not None:
        assert values['status'] == expected, (values, message)
        assert state in ('rejected', 'failed')
        assert len(planner.trajectory.messages) == published
    elif state == 'reached':
        assert planner.trajectory.wait_for(lambda m: len(m) > published, 5.0)
        assert len(planner.trajectory.messages) == published + 1
        goal = np.array([dict(zip(msg.name, msg.position))[n] for n in JOINTS])
        trajectory = planner.trajectory.messages[-1]
        check_trajectory(trajectory, blocked, model, goal, KinematicState.at_rest(here))
        # The arm executes it (an emulated controller): accepted, followed to 'succeeded'.
        planner.wait_idle()  # the node follows the execution once 'reached' is said
        controller = execute(node, trajectory, here, float(values['published_at']), JOINTS)
        assert controller.refusals == []
        np.testing.assert_allclose(controller.command.positions, goal, atol=0.01)
        ARM[:] = controller.command.positions
        assert [s[0] for s in planner.statuses(seq)][-2:] == ['executing', 'succeeded']
    else:
        assert state == 'failed' and values['status'] in (
            'local_minimum', 'max_iterations', 'timeout'), (values, message)
    planner.wait_idle()


def test_goal_refusals_are_logged_once_per_cause(planner):
    """Show that after all the generated goals, each refusal cause was logged at most once."""
    per_cause = _causes_logged_once(planner.log, 'goal ', elapsed=60.0)
    assert per_cause, 'no goal refusal was logged at all'


# --- robot descriptions -------------------------------------------------------------------

def _urdf_variants():
    no_joints = '<robot name="lonely"><link name="base_link"/></robot>'
    missing_mesh = URDF.replace('<box size="0.2 0.2 0.1"/>',
                                '<mesh filename="package://no_such_pkg/base.stl"/>')
    missing_file = URDF.replace('<box size="0.2 0.2 0.1"/>',
                                '<mesh filename="file:///no/such/base.stl"/>')
    bad_limit = URDF.replace('lower="-3.1"', 'lower="nan"')
    return st.one_of(
        st.text(max_size=200),
        st.integers(0, len(URDF)).map(lambda i: URDF[:i]),
        st.sampled_from([no_joints, missing_mesh, missing_file, bad_limit, '', '<robot/>',
                         '<?xml version="1.0"?><robot name="x"><joint/></robot>',
                         URDF.replace('<robot name="two_link">', '<robot>'),
                         URDF.replace('parent link="base_link"', 'parent link="nowhere"')]))


@_settings(40)
@given(text=_urdf_variants())
def test_robot_descriptions_never_kill_the_planning_thread(planner, text):
    """Show that any description gives a model or a clear refusal of the next goal."""
    COUNTS['robot_descriptions'] += 1
    node = planner.node
    node._on_description(String(data=text))
    planner.wait_idle()
    assert node._worker.is_alive()
    node._on_joint_state(JointState(name=list(JOINTS), position=[0.0, 0.0]))
    with node._lock:
        seq = node._goal_seq + 1
        model = node._model
    node._on_goal(JointState(name=list(JOINTS), position=[0.1, 0.1]))
    state, values, message = planner.final(seq)
    if model is None:
        assert values['status'] == 'no_robot_model' and 'cannot be used' in message
    else:
        assert state in ('reached', 'failed', 'rejected') and message
    planner.wait_idle()


def test_good_description_restores_planning(planner):
    """Show that after the generated descriptions the robot is back and a goal is reached."""
    node = planner.node
    node._on_description(String(data=URDF))
    planner.wait_idle()
    assert node._model is not None and node._model.name == 'two_link'
    node._on_joint_state(JointState(name=list(JOINTS), position=[0.0, 0.0]))
    with node._lock:
        seq = node._goal_seq + 1
    node._on_goal(JointState(name=list(JOINTS), position=[-0.5, 0.3]))
    assert planner.final(seq)[0] == 'reached'
    _causes_logged_once(planner.log, 'the robot description', elapsed=60.0)


# --- scene and parameter files ------------------------------------------------------------

yaml_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10, 10), st.floats(allow_nan=True),
              st.text(max_size=6), st.sampled_from(['box', 'sphere', 'cylinder', 'mesh'])),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=8)
obstacle_entries = st.fixed_dictionaries(
    {'name': st.one_of(st.text(max_size=4), st.just('o')),
     'type': st.sampled_from(['box', 'sphere', 'cylinder', 'mesh', 'cone'])},
    optional={'position': st.one_of(st.lists(st.floats(allow_nan=True), max_size=4),
                                    yaml_values),
              'orientation': st.lists(st.floats(allow_nan=True), max_size=5),
              'size': st.lists(st.floats(-1, 1), max_size=4), 'radius': yaml_values,
              'length': yaml_values, 'file': st.sampled_from(['', 'x.stl', 'http://a/b']),
              'scale': yaml_values, 'colour': yaml_values})
scene_documents = st.one_of(
    yaml_values,
    st.fixed_dictionaries(
        {}, optional={'version': st.sampled_from([1, 2, 'one']),
                      'robot': st.one_of(yaml_values, st.fixed_dictionaries(
                          {}, optional={'urdf': yaml_values, 'package_paths': yaml_values,
                                        'srdf': yaml_values})),
                      'joints': yaml_values,
                      'start': st.one_of(yaml_values, st.dictionaries(
                          st.sampled_from(JOINTS), st.floats(allow_nan=True))),
                      'goal': yaml_values, 'fixed': yaml_values,
                      'obstacles': st.one_of(yaml_values, st.lists(obstacle_entries,
                                                                   max_size=3))}))


@_settings(200)
@given(document=scene_documents, raw=st.one_of(st.none(), st.text(max_size=40)))
def test_scene_files_load_or_raise_input_error(tmp_path_factory, document, raw):
    """Show that load_scene on any YAML (or text) returns a scene or raises InputError."""
    COUNTS['scene_files'] += 1
    path = tmp_path_factory.getbasetemp() / 'scene.yaml'
    path.write_text(raw if raw is not None else yaml.safe_dump(document))
    try:
        scene = load_scene(str(path))
    except PlannerError as error:
        assert str(error)
        return
    for obstacle in scene.obstacles:
        assert np.all(np.isfinite(obstacle.T_world_obstacle))
    assert all(math.isfinite(v) for v in list(scene.start.values()) + list(scene.goal.values()))


parameter_values = st.one_of(
    yaml_values, st.floats(-1e7, 1e7), st.integers(-10, 10 ** 8),
    st.lists(st.floats(allow_nan=True), max_size=6), st.lists(st.text(max_size=5), max_size=3))
parameter_documents = st.one_of(
    yaml_values,
    st.dictionaries(st.sampled_from(sorted(PARAMETERS) + ['unknown']), parameter_values,
                    max_size=4).map(lambda d: {'/**': {'ros__parameters': d}}),
    st.dictionaries(st.sampled_from(sorted(PARAMETERS)), parameter_values, max_size=4),
    st.dictionaries(st.sampled_from(['/**', 'planner', 'workspace_pf_planner']),
                    st.one_of(yaml_values, st.just({'ros__parameters': None})), max_size=2))


@_settings(200)
@given(document=parameter_documents)
def test_parameter_files_load_or_raise_parameter_error(tmp_path_factory, document):
    """Show that from_yaml on any document gives a valid parameter set or a PlannerError."""
    COUNTS['parameter_files'] += 1
    path = tmp_path_factory.getbasetemp() / 'params.yaml'
    path.write_text(yaml.safe_dump(document))
    try:
        params = PlannerParameters.from_yaml(str(path))
    except PlannerError as error:
        assert str(error)
        return
    for name, spec in PARAMETERS.items():
        value = getattr(params, name)
        if spec.minimum is not None:
            assert spec.minimum <= value <= spec.maximum, (name, value)


def test_callbacks_run_concurrently_with_the_planning_thread(planner):
    """Show that callbacks from two threads at once with a plan running raise nothing."""
    node = planner.node
    errors = []

    def flood():
        try:
            for i in range(300):
                node._on_joint_state(JointState(name=list(JOINTS), position=[0.001 * i, 0.0]))
        except Exception as error:  # noqa: B902 - the assertion below reports it.
            errors.append(error)

    thread = threading.Thread(target=flood)
    thread.start()
    for _ in range(5):
        node._on_goal(JointState(name=list(JOINTS), position=[1.0, 0.5]))
    thread.join()
    planner.wait_idle()
    assert not errors and node._worker.is_alive() and node._monitor.is_alive()


def test_repeated_obstacle_arrays_are_recognised_without_changing_meaning(planner):
    """Show a byte-identical MarkerArray is skipped, yet re-adds what was deleted meanwhile."""
    from rclpy.serialization import serialize_message
    node = planner.node
    box = Marker(ns='repeat', id=0, type=Marker.CUBE, action=Marker.ADD)
    box.header.frame_id = 'base_link'
    box.pose.position.x, box.pose.orientation.w = 2.5, 1.0
    box.scale.x = box.scale.y = box.scale.z = 0.1
    data = serialize_message(MarkerArray(markers=[box]))
    node._on_raw_markers(data)
    entry = node._store._entries[('repeat', 0)]
    node._on_raw_markers(data)
    assert node._store._entries[('repeat', 0)].local is entry.local  # not rebuilt
    delete = Marker(ns='repeat', id=0, action=Marker.DELETE)
    node._on_marker(delete)
    assert ('repeat', 0) not in node._store._entries
    node._on_raw_markers(data)
    assert ('repeat', 0) in node._store._entries
    node._on_raw_markers(b'\x00\x01garbage')  # unreadable CDR: refused, logged
    node._on_marker(delete)


def test_held_joint_jitter_rebuilds_the_geometry_but_keeps_the_sampled_pairs(context):
    """Show a held joint that moves a little rebuilds the geometry with the pairs it had.

    With joint2 held, the planning thread builds the geometry from the joint state; a move
    of 1e-5 rad (an encoder's noise) gives a new geometry with the same sampled pairs, a move
    beyond ``PAIR_REUSE_TOLERANCE`` samples them again.
    """
    node = InProcessNode(context, robot_description=URDF, planned_joints=['joint1'],
                         joint_state_timeout=0.0, publish_markers=False)
    try:
        def geometry_for(joint2):
            node.node._on_joint_state(JointState(name=list(JOINTS), position=[0.0, joint2]))
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline:
                with node.node._lock:
                    cache = node.node._geometry_cache
                    geometry, sampled = cache.geometry, cache.sampled_pairs
                if geometry is not None and \
                        geometry.model.held_positions.get('joint2') == joint2:
                    return geometry, sampled
                time.sleep(0.02)
            pytest.fail(f'no planning geometry for joint2 = {joint2}')
        first, sampled = geometry_for(0.3)
        assert sampled[1] == {'joint2': 0.3}
        jittered, kept = geometry_for(0.3 + 1e-5)
        assert jittered is not first and kept is sampled
        assert jittered.self_pairs == first.self_pairs
        moved, resampled = geometry_for(0.3 + 10 * PAIR_REUSE_TOLERANCE)
        assert resampled is not sampled and resampled[1] == {'joint2': 0.3 + 0.01}
    finally:
        node.destroy()
