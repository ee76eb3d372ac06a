# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of a cloud as an obstacle layer: self filter, merged boxes, obstacles."""

import numpy as np

from cloud_helpers import cloud_message, robot_surface
from conftest import PANDA_READY
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.perception.cloud_layer import CloudIntake, merge_cells
from workspace_pf_planner.perception.pointcloud import cloud_fields
from workspace_pf_planner.perception.self_filter import SelfFilter
from workspace_pf_planner.perception.voxel_filter import VoxelGrid


def boxes_to_cells(grid, centres, half):
    """Return the sorted flat cells the boxes cover, with repeats if they overlap."""
    cells = []
    for c, h in zip(centres, half):
        low = np.rint((c - h - np.array(grid.origin)) / grid.voxel_size).astype(int)
        high = np.rint((c + h - np.array(grid.origin)) / grid.voxel_size).astype(int)
        axes = [np.arange(a, b) for a, b in zip(low, high)]
        ijk = np.stack(np.meshgrid(*axes, indexing='ij'), -1).reshape(-1, 3)
        cells.append(np.ravel_multi_index(ijk.T, grid.shape))
    return np.sort(np.concatenate(cells))


def test_merged_boxes_hold_exactly_the_cells():
    """The boxes cover every occupied cell once and no other cell."""
    grid = VoxelGrid((0.0, 0.0, 0.0), 0.1, (12, 9, 7))
    rng = np.random.default_rng(2)
    cells = np.unique(rng.integers(0, grid.cell_count, 300))
    # A solid block too, so that the merge has something to merge.
    block = np.ravel_multi_index(np.stack(np.meshgrid(range(2, 6), range(1, 4), range(0, 5),
                                                      indexing='ij'), -1).reshape(-1, 3).T,
                                 grid.shape)
    cells = np.union1d(cells, block)
    centres, half = merge_cells(grid, cells)
    np.testing.assert_array_equal(boxes_to_cells(grid, centres, half), cells)
    assert len(centres) < len(cells)


def test_a_sensed_plane_becomes_one_box():
    """A dense rectangle of points aligned with the grid merges into a single box."""
    grid = VoxelGrid((0.0, 0.0, 0.0), 0.02, (50, 50, 50))
    x, y = np.meshgrid(np.arange(0.101, 0.5, 0.005), np.arange(0.201, 0.6, 0.005))
    points = np.stack([x.ravel(), y.ravel(), np.full(x.size, 0.305)], 1)
    centres, half = merge_cells(grid, grid.occupied(points))
    assert len(centres) == 1
    np.testing.assert_allclose(centres[0] - half[0], [0.1, 0.2, 0.3], atol=1e-9)
    np.testing.assert_allclose(centres[0] + half[0], [0.5, 0.6, 0.32], atol=1e-9)


def test_self_filter_removes_the_robot_and_keeps_a_box_near_it(panda_model, panda_geometry):
    """Points on the Panda's links at its state go; a box 10 cm from the hand stays."""
    q = np.array(PANDA_READY)
    T_links = panda_model.link_pose_array(q)
    on_links = robot_surface(panda_model, T_links, 20000)
    p_hand = T_links[panda_model.link_index('panda_hand'), :3, 3]
    rng = np.random.default_rng(3)
    box = p_hand + [0.0, 0.25, 0.0] + rng.uniform(-0.05, 0.05, (2000, 3))
    intake = CloudIntake(panda_geometry, 0.02, 0.02)
    layer = intake.take(np.vstack([on_links, box]).astype(np.float32), np.eye(4), T_links)
    kept = layer.cell_centres
    assert layer.removed_on_robot > 50
    robot_left = intake.grid.occupied(on_links)
    assert not np.intersect1d(robot_left, layer.cells).size
    np.testing.assert_array_equal(np.intersect1d(intake.grid.occupied(box), layer.cells),
                                  intake.grid.occupied(box))
    assert len(kept) == len(intake.grid.occupied(box))
    # With the arm elsewhere, its old place's cells are obstacles: the filter used the state.
    moved = panda_model.link_pose_array(q + [1.5, 0, 0, 0, 0, 0, 0])
    assert intake.take(on_links.astype(np.float32), np.eye(4), moved).cells.size > 50


def test_robot_cells_padding_reaches_nearby_cells(panda_model, panda_geometry):
    """A point 3 cm above the hand is on the robot with a 4 cm reach, not with a 1 cm one."""
    T_links = panda_model.link_pose_array(np.array(PANDA_READY))
    surface = robot_surface(panda_model, T_links, 3000)
    probe = surface[np.argmax(surface[:, 2])] + [0.0, 0.0, 0.03]
    self_filter = SelfFilter(panda_geometry)
    assert self_filter.on_robot(T_links, probe[None], 0.04)[0]
    assert not self_filter.on_robot(T_links, probe[None], 0.01)[0]


def test_cloud_in_a_camera_frame_is_an_obstacle_the_world_sees(panda_model, panda_geometry):
    """A wall seen by a camera blocks the arm where it stands as boxes and as spheres."""
    q = np.array(PANDA_READY)
    T_links = panda_model.link_pose_array(q)
    p_hand = T_links[panda_model.link_index('panda_hand'), :3, 3]
    T_planning_camera = pose_matrix(p_hand + [0.0, 0.0, 0.5])
    u, v = np.meshgrid(np.linspace(-0.1, 0.1, 60), np.linspace(-0.1, 0.1, 60))
    wall = np.stack([u.ravel(), v.ravel(), np.full(u.size, -0.5)], 1)  # at the hand
    wall[::7] = np.nan
    layer = CloudIntake(panda_geometry, 0.02, 0.0).take(
        cloud_fields(cloud_message(wall, width=60)), T_planning_camera, None)
    assert layer.points_in == 3600
    for kind in ('box', 'sphere'):
        obstacles = layer.obstacles(kind=kind)
        assert len(obstacles) == (len(layer.cells) if kind == 'sphere' else
                                  len(layer.box_centres))
        world = CollisionWorld(panda_geometry, obstacles)
        assert world.in_collision(q)
        assert not world.in_collision(q + [1.5, 0, 0, 0, 0, 0, 0])
