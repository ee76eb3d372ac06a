# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Which mesh files a MESH_RESOURCE marker may name: schemes, places, size, triangles."""

import pytest
from ros_test_support import make_marker
import trimesh
from visualization_msgs.msg import Marker

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.ros.marker_obstacles import marker_to_obstacles
from workspace_pf_planner.ros.mesh_policy import MeshLimits


def test_mesh_resource_file_and_package_uris(tmp_path):
    """Show that MESH_RESOURCE takes package:// always, file:// only below allowed directories."""
    package = tmp_path / 'my_pkg' / 'meshes'
    package.mkdir(parents=True)
    trimesh.creation.box((1, 1, 1)).export(package / 'box.stl')
    allowed = MeshLimits(allowed_directories=(str(tmp_path),))
    marker = make_marker(Marker.MESH_RESOURCE, (0.5, 0.5, 0.5))
    marker.mesh_resource = 'file://' + str(package / 'box.stl')
    with pytest.raises(InputError, match='no directories are allowed'):
        marker_to_obstacles(marker)
    [mesh] = marker_to_obstacles(marker, limits=allowed)
    assert mesh.kind == 'mesh' and mesh.mesh_path == str(package / 'box.stl')
    assert mesh.mesh_scale == (0.5, 0.5, 0.5)
    marker.mesh_resource = 'package://my_pkg/meshes/box.stl'
    [mesh] = marker_to_obstacles(marker, package_paths=[str(tmp_path)])
    assert mesh.mesh_path == str(package / 'box.stl')
    for uri in ('http://example.com/box.stl', str(package / 'box.stl'),
                'package://no_such_pkg/box.stl', 'file:///no/such/file.stl',
                'package://my_pkg/meshes/../meshes/box.stl'):
        marker.mesh_resource = uri
        with pytest.raises(InputError):
            marker_to_obstacles(marker, package_paths=[str(tmp_path)], limits=allowed)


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
    marker = make_marker(Marker.MESH_RESOURCE, (1.0, 1.0, 1.0))
    marker.mesh_resource = 'file://' + str(inside / 'ball.stl')
    limits = MeshLimits(allowed_directories=(str(inside),))
    assert len(marker_to_obstacles(marker, limits=limits)) == 1
    with pytest.raises(InputError, match='mesh_max_file_size'):
        marker_to_obstacles(marker, limits=limits._replace(max_file_size=size - 1))
    with pytest.raises(InputError, match='mesh_max_triangles'):
        marker_to_obstacles(marker, limits=limits._replace(max_triangles=319))
    for path in (outside / 'ball.stl', inside / 'link.stl'):  # A symlink does not escape.
        marker.mesh_resource = 'file://' + str(path)
        with pytest.raises(InputError, match='outside the allowed directories'):
            marker_to_obstacles(marker, limits=limits)
