# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The ~/markers array of a plan, and obstacles drawn as markers."""

import numpy as np
import pytest
from ros_test_support import reached_plan
from visualization_msgs.msg import Marker

from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.ros.marker_obstacles import marker_to_obstacles
from workspace_pf_planner.ros import visualization as vis


@pytest.fixture(scope='module')
def reached(two_link_model):
    """A reached plan of the two-link arm around one ball."""
    return reached_plan(two_link_model)


def test_obstacle_markers_round_trip():
    """Show that obstacles drawn as markers convert back to the same shapes and poses."""
    T = pose_matrix((0.1, 0.2, 0.3), (0.1, -0.2, 0.3, 0.9))
    obstacles = [Obstacle('box', 'box', T, size=(0.1, 0.2, 0.3)),
                 Obstacle('ball', 'sphere', T, radius=0.2),
                 Obstacle('can', 'cylinder', T, radius=0.05, length=0.4)]
    array = vis.obstacles_to_marker_array(obstacles, 'base_link')
    back = [marker_to_obstacles(m)[0] for m in array.markers]
    for before, after in zip(obstacles, back):
        assert after.kind == before.kind
        np.testing.assert_allclose(after.T_world_obstacle, before.T_world_obstacle, atol=1e-9)
        assert after.size == pytest.approx(before.size)
        assert after.radius == pytest.approx(before.radius)
        assert after.length == pytest.approx(before.length)


def test_plan_markers(reached):
    """Show ~/markers: a DELETEALL, the obstacles, the end-point path, points and forces."""
    world, params, result = reached
    points, forces = vis.start_forces(world, params, np.zeros(2), np.array([1.6, -0.6]))
    assert points.shape == (2, 3) and len(forces) >= 2
    path = np.array([[0, 0, 0], [1, 1, 0], [2, 0, 0]], float)
    array = vis.plan_markers('base_link', world.obstacles, path, points, forces)
    namespaces = [m.ns for m in array.markers]
    assert array.markers[0].action == Marker.DELETEALL
    assert namespaces.count('obstacles') == 1 and 'path' in namespaces
    assert 'control_points' in namespaces and 'forces' in namespaces
    assert all(m.header.frame_id == 'base_link' for m in array.markers)
