# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of the markers of the filtered cloud and of held objects."""

import numpy as np
from visualization_msgs.msg import Marker

from conftest import PANDA_READY
from workspace_pf_planner.collision.attached import attach, AttachedObject
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.perception.cloud_layer import CloudIntake
from workspace_pf_planner.ros.perception_markers import cloud_marker, held_object_markers


def test_cloud_marker_draws_each_kept_cell(panda_geometry):
    """The cloud marker is a CUBE_LIST of the kept cells, voxel-sized; no layer deletes it."""
    points = np.random.default_rng(5).uniform(0.4, 0.6, (500, 3)).astype(np.float32)
    layer = CloudIntake(panda_geometry, 0.05, 0.0).take(points, np.eye(4), None)
    marker = cloud_marker(layer, 'panda_link0')
    assert marker.type == Marker.CUBE_LIST and marker.scale.x == 0.05
    assert len(marker.points) == len(layer.cells)
    np.testing.assert_allclose([[p.x, p.y, p.z] for p in marker.points], layer.cell_centres)
    assert cloud_marker(None, 'panda_link0').action == Marker.DELETE


def test_held_objects_are_drawn_where_their_link_holds_them(panda_model):
    """A box held 10 cm below panda_hand is drawn at the hand's pose times its offset."""
    box = Obstacle('part', 'box', pose_matrix([0.0, 0.0, 0.1]), size=(0.04, 0.04, 0.04))
    held = attach(panda_model, [AttachedObject(box, 'panda_hand')])
    q = np.array(PANDA_READY)
    (marker,) = held_object_markers(held, q, 'panda_link0').markers
    T = panda_model.link_pose_array(q)[panda_model.link_index('panda_hand')]
    expected = T @ [0.0, 0.0, 0.1, 1.0]
    assert marker.type == Marker.CUBE
    np.testing.assert_allclose([marker.pose.position.x, marker.pose.position.y,
                                marker.pose.position.z], expected[:3], atol=1e-9)
    assert not held_object_markers(panda_model, q, 'panda_link0').markers
