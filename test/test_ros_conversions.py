# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Messages to and from core types, with real rclpy messages and no rclpy.init."""

import math
from pathlib import Path

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point
import numpy as np
import pytest
from sensor_msgs.msg import JointState
import trimesh
from visualization_msgs.msg import Marker

from workspace_pf_planner import ros_conversions as conv
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.geometry import CollisionWorld, Obstacle, pose_matrix, RobotGeometry
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planner import Planner
from workspace_pf_planner.robot_model import RobotModel

REPO_ROOT = Path(__file__).resolve().parent.parent
TWO_LINK = REPO_ROOT / 'config' / 'two_link.urdf'


@pytest.fixture(scope='module')
def model():
    """The seed's two-link arm."""
    return RobotModel.from_urdf_file(str(TWO_LINK))


def _marker(kind, scale=(1.0, 1.0, 1.0), ns='test', marker_id=1, frame='base_link',
            position=(0.0, 0.0, 0.0), orientation=(0.0, 0.0, 0.0, 1.0), points=()):
    marker = Marker(ns=ns, id=marker_id, type=kind, action=Marker.ADD)
    marker.header.frame_id = frame
    marker.scale.x, marker.scale.y, marker.scale.z = scale
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = position
    o = marker.pose.orientation
    o.x, o.y, o.z, o.w = orientation
    marker.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points]
    return marker


def _root(frame):
    return np.eye(4) if frame == 'base_link' else None


def test_cube_scale_is_full_size():
    """Show that a CUBE's scale is its full extent and its pose is kept."""
    q = (0.0, 0.0, math.sin(0.3), math.cos(0.3))
    [box] = conv.marker_to_obstacles(_marker(Marker.CUBE, (0.2, 0.4, 0.6), position=(1, 2, 3),
                                             orientation=q))
    assert box.kind == 'box' and box.size == (0.2, 0.4, 0.6)
    assert box.name == 'test/1'
    np.testing.assert_allclose(box.T_world_obstacle, pose_matrix((1, 2, 3), q))


def test_sphere_scale_is_diameter_and_ellipsoid_is_enclosed():
    """Show that SPHERE scale holds diameters; a non-uniform one takes the largest half-axis."""
    [ball] = conv.marker_to_obstacles(_marker(Marker.SPHERE, (0.3, 0.3, 0.3)))
    assert ball.kind == 'sphere' and ball.radius == pytest.approx(0.15)
    [ellipsoid] = conv.marker_to_obstacles(_marker(Marker.SPHERE, (0.2, 0.5, 0.3)))
    assert ellipsoid.radius == pytest.approx(0.25)


def test_cylinder_scale_is_diameters_and_height():
    """Show that CYLINDER scale.x/y are diameters (larger wins) and scale.z the height."""
    [can] = conv.marker_to_obstacles(_marker(Marker.CYLINDER, (0.1, 0.12, 0.5)))
    assert can.kind == 'cylinder'
    assert can.radius == pytest.approx(0.06) and can.length == pytest.approx(0.5)


def test_zero_quaternion_is_identity_and_bad_scale_refused():
    """Show that the default all-zero quaternion is identity and non-positive scales fail."""
    [box] = conv.marker_to_obstacles(_marker(Marker.CUBE, (1, 1, 1), orientation=(0, 0, 0, 0)))
    np.testing.assert_allclose(box.T_world_obstacle, np.eye(4))
    for scale in ((0.0, 1.0, 1.0), (-1.0, 1.0, 1.0), (float('nan'), 1.0, 1.0)):
        with pytest.raises(InputError, match='scale'):
            conv.marker_to_obstacles(_marker(Marker.CUBE, scale))


def test_list_markers_are_sets_of_primitives():
    """Show that CUBE_LIST, SPHERE_LIST and POINTS give one primitive per point, in the pose."""
    points = [(1.0, 0.0, 0.0), (0.0, 2.0, 0.0)]
    turn = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # 90 deg about z
    cubes = conv.marker_to_obstacles(_marker(Marker.CUBE_LIST, (0.1, 0.2, 0.3),
                                             position=(0, 0, 1), orientation=turn,
                                             points=points))
    assert [c.name for c in cubes] == ['test/1/0', 'test/1/1']
    assert all(c.kind == 'box' and c.size == (0.1, 0.2, 0.3) for c in cubes)
    np.testing.assert_allclose(cubes[0].T_world_obstacle[:3, 3], [0, 1, 1], atol=1e-12)
    np.testing.assert_allclose(cubes[1].T_world_obstacle[:3, 3], [-2, 0, 1], atol=1e-12)
    spheres = conv.marker_to_obstacles(_marker(Marker.SPHERE_LIST, (0.2, 0.2, 0.4),
                                               points=points))
    assert [s.radius for s in spheres] == pytest.approx([0.2, 0.2])
    dots = conv.marker_to_obstacles(_marker(Marker.POINTS, (0.04, 0.06, 0.0), points=points))
    assert [d.kind for d in dots] == ['sphere', 'sphere']
    assert dots[0].radius == pytest.approx(0.03)
    with pytest.raises(InputError, match='without points'):
        conv.marker_to_obstacles(_marker(Marker.SPHERE_LIST, (0.1, 0.1, 0.1)))


def test_triangle_list_becomes_a_cached_mesh(tmp_path):
    """Show that a TRIANGLE_LIST is written once as an STL and loads as the same triangles."""
    tetra = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0], [0, 1, 0], [0, 0, 1],
                      [0, 0, 0], [0, 0, 1], [1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    marker = _marker(Marker.TRIANGLE_LIST, (2.0, 2.0, 2.0), points=tetra)
    [mesh] = conv.marker_to_obstacles(marker, cache_dir=str(tmp_path))
    assert mesh.kind == 'mesh' and mesh.mesh_scale == (2.0, 2.0, 2.0)
    loaded = trimesh.load(mesh.mesh_path, force='mesh', process=False)
    assert len(loaded.faces) == 4
    np.testing.assert_allclose(np.asarray(loaded.triangles).reshape(-1, 3), tetra, atol=1e-6)
    [again] = conv.marker_to_obstacles(marker, cache_dir=str(tmp_path))
    assert again.mesh_path == mesh.mesh_path
    assert len(list(tmp_path.iterdir())) == 1
    with pytest.raises(InputError, match='multiple of 3'):
        conv.marker_to_obstacles(_marker(Marker.TRIANGLE_LIST, points=tetra[:4]),
                                 cache_dir=str(tmp_path))


def test_mesh_resource_file_and_package_uris(tmp_path):
    """Show that MESH_RESOURCE takes package:// always, file:// only below allowed directories."""
    package = tmp_path / 'my_pkg' / 'meshes'
    package.mkdir(parents=True)
    trimesh.creation.box((1, 1, 1)).export(package / 'box.stl')
    allowed = conv.MeshLimits(allowed_directories=(str(tmp_path),))
    marker = _marker(Marker.MESH_RESOURCE, (0.5, 0.5, 0.5))
    marker.mesh_resource = 'file://' + str(package / 'box.stl')
    with pytest.raises(InputError, match='no directories are allowed'):
        conv.marker_to_obstacles(marker)
    [mesh] = conv.marker_to_obstacles(marker, limits=allowed)
    assert mesh.kind == 'mesh' and mesh.mesh_path == str(package / 'box.stl')
    assert mesh.mesh_scale == (0.5, 0.5, 0.5)
    marker.mesh_resource = 'package://my_pkg/meshes/box.stl'
    [mesh] = conv.marker_to_obstacles(marker, package_paths=[str(tmp_path)])
    assert mesh.mesh_path == str(package / 'box.stl')
    for uri in ('http://example.com/box.stl', str(package / 'box.stl'),
                'package://no_such_pkg/box.stl', 'file:///no/such/file.stl',
                'package://my_pkg/meshes/../meshes/box.stl'):
        marker.mesh_resource = uri
        with pytest.raises(InputError):
            conv.marker_to_obstacles(marker, package_paths=[str(tmp_path)], limits=allowed)


def test_mesh_resource_limits_and_allowed_directories(tmp_path):
    """Show that size, triangle count and allowed directories bound MESH_RESOURCE markers."""
    inside, outside = tmp_path / 'inside', tmp_path / 'outside'
    inside.mkdir()
    outside.mkdir()
    sphere = trimesh.creation.icosphere(subdivisions=2)  # 320 triangles
    sphere.export(inside / 'ball.stl')
    sphere.export(outside / 'ball.stl')
    (inside / 'link.stl').symlink_to(outside / 'ball.stl')
    size = (inside / 'ball.stl').stat().st_size
    marker = _marker(Marker.MESH_RESOURCE, (1.0, 1.0, 1.0))
    marker.mesh_resource = 'file://' + str(inside / 'ball.stl')
    limits = conv.MeshLimits(allowed_directories=(str(inside),))
    assert len(conv.marker_to_obstacles(marker, limits=limits)) == 1
    with pytest.raises(InputError, match='mesh_max_file_size'):
        conv.marker_to_obstacles(marker, limits=limits._replace(max_file_size=size - 1))
    with pytest.raises(InputError, match='mesh_max_triangles'):
        conv.marker_to_obstacles(marker, limits=limits._replace(max_triangles=319))
    for path in (outside / 'ball.stl', inside / 'link.stl'):  # A symlink does not escape.
        marker.mesh_resource = 'file://' + str(path)
        with pytest.raises(InputError, match='outside the allowed directories'):
            conv.marker_to_obstacles(marker, limits=limits)


@pytest.mark.parametrize('kind', [Marker.ARROW, Marker.LINE_STRIP, Marker.LINE_LIST,
                                  Marker.TEXT_VIEW_FACING, 42])
def test_unsupported_marker_types_are_refused_by_name(kind):
    """Show that non-obstacle marker types are refused with their type named."""
    with pytest.raises(InputError, match='not an obstacle shape'):
        conv.marker_to_obstacles(_marker(kind))
    store = conv.ObstacleStore()
    error = store.apply(_marker(kind), 0.0, _root)
    assert error is not None and error.cause == 'type' and len(store) == 0


def test_store_add_modify_delete_deleteall():
    """Show ADD/MODIFY replacing by (ns, id), DELETE of one, DELETEALL per ns and overall."""
    store = conv.ObstacleStore()
    for ns, marker_id in (('a', 1), ('a', 2), ('b', 1)):
        assert store.apply(_marker(Marker.CUBE, ns=ns, marker_id=marker_id), 0.0, _root) is None
    assert store.apply(_marker(Marker.SPHERE, (0.2, 0.2, 0.2), ns='a', marker_id=1), 0.0,
                       _root) is None
    obstacles, _ = store.snapshot(0.0, _root)
    kinds = {o.name: o.kind for o in obstacles}
    assert kinds == {'a/1': 'sphere', 'a/2': 'box', 'b/1': 'box'}
    delete = _marker(Marker.CUBE, ns='a', marker_id=2)
    delete.action = Marker.DELETE
    store.apply(delete, 0.0, _root)
    assert sorted(o.name for o in store.snapshot(0.0, _root)[0]) == ['a/1', 'b/1']
    delete_ns = Marker(ns='a', action=Marker.DELETEALL)
    store.apply(delete_ns, 0.0, _root)
    assert [o.name for o in store.snapshot(0.0, _root)[0]] == ['b/1']
    store.apply(Marker(action=Marker.DELETEALL), 0.0, _root)
    assert store.snapshot(0.0, _root)[0] == []


def test_refused_add_keeps_previous_entry():
    """Show that a bad MODIFY leaves the entry it would have replaced in place."""
    store = conv.ObstacleStore()
    store.apply(_marker(Marker.CUBE), 0.0, _root)
    error = store.apply(_marker(Marker.CUBE, (0.0, 1.0, 1.0)), 0.0, _root)
    assert error is not None and 'scale' in error.message
    [box] = store.snapshot(0.0, _root)[0]
    assert box.size == (1.0, 1.0, 1.0)


def test_lifetime_expires_entries():
    """Show that a marker with a lifetime disappears after it; zero lifetime is forever."""
    store = conv.ObstacleStore()
    brief = _marker(Marker.CUBE, marker_id=1)
    brief.lifetime = Duration(sec=1, nanosec=500_000_000)
    store.apply(brief, 10.0, _root)
    store.apply(_marker(Marker.CUBE, marker_id=2), 10.0, _root)
    assert len(store.snapshot(11.4, _root)[0]) == 2
    assert [o.name for o in store.snapshot(11.6, _root)[0]] == ['test/2']
    assert [o.name for o in store.snapshot(1e9, _root)[0]] == ['test/2']


def test_frames_root_link_and_unknown(model):
    """Show that link frames are placed by forward kinematics and unknown frames are named."""
    state = {'joint1': math.pi / 2, 'joint2': 0.0}
    resolve = conv.frame_resolver(model, model.root_link, state)
    store = conv.ObstacleStore()
    assert store.apply(_marker(Marker.CUBE, frame='link2', position=(0.5, 0, 0)), 0.0,
                       resolve) is None
    [box] = store.snapshot(0.0, resolve)[0]
    # link2's origin is at the elbow, (0, 1, 0) with joint1 at 90 degrees; +x of link2 is +y.
    np.testing.assert_allclose(box.T_world_obstacle[:3, 3], [0.0, 1.5, 0.0], atol=1e-12)
    error = store.apply(_marker(Marker.CUBE, frame='camera_optical', marker_id=7), 0.0,
                        resolve)
    assert error.cause == 'frame' and 'camera_optical' in error.message
    error = store.apply(_marker(Marker.CUBE, frame='', marker_id=8), 0.0, resolve)
    assert error.cause == 'frame'
    # Leading slashes (tf1 style) name the same frame.
    assert store.apply(_marker(Marker.CUBE, frame='/base_link', marker_id=9), 0.0,
                       resolve) is None


def test_markers_before_the_robot_are_placed_later(model):
    """Show that a marker arriving before the robot waits, then is placed or dropped."""
    store = conv.ObstacleStore()
    early = conv.frame_resolver(None, '', None)
    assert store.apply(_marker(Marker.CUBE, frame='link1', marker_id=1), 0.0, early) is None
    assert store.apply(_marker(Marker.CUBE, frame='elsewhere', marker_id=2), 0.0,
                       early) is None
    assert store.snapshot(0.0, early) == ([], [])
    resolve = conv.frame_resolver(model, model.root_link, {'joint1': 0.0, 'joint2': 0.0})
    obstacles, errors = store.snapshot(0.0, resolve)
    assert [o.name for o in obstacles] == ['test/1']
    assert len(errors) == 1 and 'elsewhere' in errors[0].message
    assert len(store) == 1


def test_joint_state_merging_and_refusals():
    """Show partial JointStates merge by name and malformed ones are refused whole."""
    state = conv.merge_joint_state({}, JointState(name=['a', 'b'], position=[1.0, 2.0]))
    state = conv.merge_joint_state(state, JointState(name=['b', 'c'], position=[3.0, 4.0]))
    assert state == {'a': 1.0, 'b': 3.0, 'c': 4.0}
    for bad, words in ((JointState(name=['a', 'b'], position=[1.0]), 'names but'),
                       (JointState(name=['a'], position=[float('nan')]), 'non-finite'),
                       (JointState(name=['a'], position=[float('inf')]), 'non-finite'),
                       (JointState(name=['a', 'a'], position=[1.0, 2.0]), 'more than once'),
                       (JointState(name=[''], position=[1.0]), 'empty')):
        with pytest.raises(InputError, match=words):
            conv.merge_joint_state(state, bad)


def test_goal_configuration_checks_names(model):
    """Show goals are ordered by the planned joints and unknown or missing names refused."""
    q = conv.goal_configuration({'joint2': -0.5, 'joint1': 1.0}, model.joint_names)
    np.testing.assert_array_equal(q, [1.0, -0.5])
    with pytest.raises(InputError, match='unknown joints'):
        conv.goal_configuration({'joint1': 1.0, 'joint2': 0.0, 'elbow': 0.1},
                                model.joint_names)
    with pytest.raises(InputError, match='no position'):
        conv.goal_configuration({'joint1': 1.0}, model.joint_names)


@pytest.fixture(scope='module')
def reached(model):
    """A reached plan of the two-link arm around one ball."""
    params = PlannerParameters.from_yaml(str(REPO_ROOT / 'config' / 'two_link.yaml'))
    world = CollisionWorld(RobotGeometry(model), [Obstacle(
        'ball', 'sphere', pose_matrix((1.76, 1.33, 0.0)), radius=0.15)])
    result = Planner(world, params).plan(np.zeros(2), np.array([1.6, -0.6]))
    assert result.reached, result.message
    return world, params, result


def test_trajectory_to_msg(reached):
    """Show the JointTrajectory: names, first point the start, increasing times, velocities."""
    _, _, result = reached
    msg = conv.trajectory_to_msg(result, frame_id='base_link')
    assert list(msg.joint_names) == ['joint1', 'joint2']
    assert msg.header.frame_id == 'base_link'
    assert len(msg.points) == len(result.trajectory.times)
    np.testing.assert_allclose(msg.points[0].positions, [0.0, 0.0])
    np.testing.assert_allclose(msg.points[-1].positions, result.trajectory.positions[-1])
    times = [conv.duration_to_seconds(p.time_from_start) for p in msg.points]
    assert times[0] == 0.0 and all(b > a for a, b in zip(times, times[1:]))
    np.testing.assert_allclose(times, result.trajectory.times, atol=1e-9)
    for point, v in zip(msg.points, result.trajectory.velocities):
        np.testing.assert_allclose(point.velocities, v)


def test_trajectory_refused_for_failed_plans(reached):
    """Show that a result that did not reach its goal has no trajectory message."""
    _, _, result = reached
    from dataclasses import replace
    with pytest.raises(InputError, match='only a reached plan'):
        conv.trajectory_to_msg(replace(result, status='local_minimum'))


def test_status_message(reached):
    """Show the DiagnosticStatus levels and values for reached, failed and rejected goals."""
    _, _, result = reached
    msg = conv.status_to_msg('reached', 3, name='/planner', hardware_id='two_link',
                             status='reached', message=result.message, result=result)
    values = conv.status_values(msg)
    assert msg.level == conv.LEVEL_OK and msg.name == '/planner'
    assert msg.hardware_id == 'two_link'
    assert values['state'] == 'reached' and values['goal_id'] == '3'
    assert int(values['iterations']) == result.iterations
    assert float(values['planning_time']) == pytest.approx(result.planning_time, abs=1e-6)
    assert float(values['min_clearance']) == pytest.approx(result.min_clearance, abs=1e-6)
    assert conv.status_to_msg('failed', 1, name='n', hardware_id='').level == conv.LEVEL_WARN
    rejected = conv.status_to_msg('rejected', 1, name='n', hardware_id='',
                                  status='invalid_input', message='why')
    assert rejected.level == conv.LEVEL_ERROR and rejected.message == 'why'
    assert conv.status_values(rejected)['status'] == 'invalid_input'


def test_obstacle_markers_round_trip():
    """Show that obstacles drawn as markers convert back to the same shapes and poses."""
    T = pose_matrix((0.1, 0.2, 0.3), (0.1, -0.2, 0.3, 0.9))
    obstacles = [Obstacle('box', 'box', T, size=(0.1, 0.2, 0.3)),
                 Obstacle('ball', 'sphere', T, radius=0.2),
                 Obstacle('can', 'cylinder', T, radius=0.05, length=0.4)]
    array = conv.obstacles_to_marker_array(obstacles, 'base_link')
    back = [conv.marker_to_obstacles(m)[0] for m in array.markers]
    for before, after in zip(obstacles, back):
        assert after.kind == before.kind
        np.testing.assert_allclose(after.T_world_obstacle, before.T_world_obstacle, atol=1e-9)
        assert after.size == pytest.approx(before.size)
        assert after.radius == pytest.approx(before.radius)
        assert after.length == pytest.approx(before.length)


def test_plan_markers(reached):
    """Show ~/markers: a DELETEALL, the obstacles, the end-point path, points and forces."""
    world, params, result = reached
    points, forces = conv.start_forces(world, params, np.zeros(2), np.array([1.6, -0.6]))
    assert points.shape == (2, 3) and len(forces) >= 2
    path = np.array([[0, 0, 0], [1, 1, 0], [2, 0, 0]], float)
    array = conv.plan_markers('base_link', world.obstacles, path, points, forces)
    namespaces = [m.ns for m in array.markers]
    assert array.markers[0].action == Marker.DELETEALL
    assert namespaces.count('obstacles') == 1 and 'path' in namespaces
    assert 'control_points' in namespaces and 'forces' in namespaces
    assert all(m.header.frame_id == 'base_link' for m in array.markers)


def test_marker_names_that_clash_are_refused():
    """Show that a CUBE 'a/1' id 0 cannot take the name 'a/1/0' of a list marker's point."""
    store = conv.ObstacleStore()
    points = _marker(Marker.SPHERE_LIST, (0.1, 0.1, 0.1), ns='a', marker_id=1,
                     points=[(0, 0, 1), (0, 1, 1)])
    assert store.apply(points, 0.0, _root) is None
    cube = _marker(Marker.CUBE, (0.1, 0.1, 0.1), ns='a/1', marker_id=0)
    error = store.apply(cube, 0.0, _root)
    assert error is not None and error.cause == 'name' and "'a/1/0'" in error.message
    obstacles, _ = store.snapshot(0.0, _root)
    assert sorted(o.name for o in obstacles) == ['a/1/0', 'a/1/1']
    points.action = Marker.DELETE
    assert store.apply(points, 0.0, _root) is None
    assert store.apply(cube, 0.0, _root) is None  # The name is free again.
    assert [o.name for o in store.snapshot(0.0, _root)[0]] == ['a/1/0']
