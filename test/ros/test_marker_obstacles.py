# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Markers to obstacles as RViz draws them, with real messages and no rclpy.init."""

import math

import numpy as np
import pytest
from ros_test_support import make_marker
import trimesh
from visualization_msgs.msg import Marker

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.ros.marker_obstacles import marker_to_obstacles


def test_cube_scale_is_full_size():
    """Show that a CUBE's scale is its full extent and its pose is kept."""
    q = (0.0, 0.0, math.sin(0.3), math.cos(0.3))
    [box] = marker_to_obstacles(make_marker(Marker.CUBE, (0.2, 0.4, 0.6), position=(1, 2, 3),
                                            orientation=q))
    assert box.kind == 'box' and box.size == (0.2, 0.4, 0.6)
    assert box.name == 'test/1'
    np.testing.assert_allclose(box.T_world_obstacle, pose_matrix((1, 2, 3), q))


def test_sphere_scale_is_diameter_and_ellipsoid_is_enclosed():
    """Show that SPHERE scale holds diameters; a non-uniform one takes the largest half-axis."""
    [ball] = marker_to_obstacles(make_marker(Marker.SPHERE, (0.3, 0.3, 0.3)))
    assert ball.kind == 'sphere' and ball.radius == pytest.approx(0.15)
    [ellipsoid] = marker_to_obstacles(make_marker(Marker.SPHERE, (0.2, 0.5, 0.3)))
    assert ellipsoid.radius == pytest.approx(0.25)


def test_cylinder_scale_is_diameters_and_height():
    """Show that CYLINDER scale.x/y are diameters (larger wins) and scale.z the height."""
    [can] = marker_to_obstacles(make_marker(Marker.CYLINDER, (0.1, 0.12, 0.5)))
    assert can.kind == 'cylinder'
    assert can.radius == pytest.approx(0.06) and can.length == pytest.approx(0.5)


def test_zero_quaternion_is_identity_and_bad_scale_refused():
    """Show that the default all-zero quaternion is identity and non-positive scales fail."""
    [box] = marker_to_obstacles(make_marker(Marker.CUBE, (1, 1, 1), orientation=(0, 0, 0, 0)))
    np.testing.assert_allclose(box.T_world_obstacle, np.eye(4))
    for scale in ((0.0, 1.0, 1.0), (-1.0, 1.0, 1.0), (float('nan'), 1.0, 1.0)):
        with pytest.raises(InputError, match='scale'):
            marker_to_obstacles(make_marker(Marker.CUBE, scale))


def test_list_markers_are_sets_of_primitives():
    """Show that CUBE_LIST, SPHERE_LIST and POINTS give one primitive per point, in the pose."""
    points = [(1.0, 0.0, 0.0), (0.0, 2.0, 0.0)]
    turn = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # 90 deg about z
    cubes = marker_to_obstacles(make_marker(Marker.CUBE_LIST, (0.1, 0.2, 0.3),
                                            position=(0, 0, 1), orientation=turn,
                                            points=points))
    assert [c.name for c in cubes] == ['test/1/0', 'test/1/1']
    assert all(c.kind == 'box' and c.size == (0.1, 0.2, 0.3) for c in cubes)
    np.testing.assert_allclose(cubes[0].T_world_obstacle[:3, 3], [0, 1, 1], atol=1e-12)
    np.testing.assert_allclose(cubes[1].T_world_obstacle[:3, 3], [-2, 0, 1], atol=1e-12)
    spheres = marker_to_obstacles(make_marker(Marker.SPHERE_LIST, (0.2, 0.2, 0.4),
                                              points=points))
    assert [s.radius for s in spheres] == pytest.approx([0.2, 0.2])
    dots = marker_to_obstacles(make_marker(Marker.POINTS, (0.04, 0.06, 0.0), points=points))
    assert [d.kind for d in dots] == ['sphere', 'sphere']
    assert dots[0].radius == pytest.approx(0.03)
    with pytest.raises(InputError, match='without points'):
        marker_to_obstacles(make_marker(Marker.SPHERE_LIST, (0.1, 0.1, 0.1)))


def test_triangle_list_becomes_a_cached_mesh(tmp_path):
    """Show that a TRIANGLE_LIST is written once as an STL and loads as the same triangles."""
    tetra = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0], [0, 1, 0], [0, 0, 1],
                      [0, 0, 0], [0, 0, 1], [1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    marker = make_marker(Marker.TRIANGLE_LIST, (2.0, 2.0, 2.0), points=tetra)
    [mesh] = marker_to_obstacles(marker, cache_dir=str(tmp_path))
    assert mesh.kind == 'mesh' and mesh.mesh_scale == (2.0, 2.0, 2.0)
    loaded = trimesh.load(mesh.mesh_path, force='mesh', process=False)
    assert len(loaded.faces) == 4
    np.testing.assert_allclose(np.asarray(loaded.triangles).reshape(-1, 3), tetra, atol=1e-6)
    [again] = marker_to_obstacles(marker, cache_dir=str(tmp_path))
    assert again.mesh_path == mesh.mesh_path
    assert len(list(tmp_path.iterdir())) == 1
    with pytest.raises(InputError, match='multiple of 3'):
        marker_to_obstacles(make_marker(Marker.TRIANGLE_LIST, points=tetra[:4]),
                            cache_dir=str(tmp_path))
