# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of a cloud as an obstacle layer: self filter, merged boxes, obstacles."""

import numpy as np
import pytest

from cloud_helpers import cloud_message, robot_surface
from conftest import PANDA_READY
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.perception.cloud_layer import (CloudIntake, merge_cells,
                                                         merge_point_boxes)
from workspace_pf_planner.perception.grid_alignment import grid_pose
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


def inside_any(points, centres, half, slack=1e-9):
    """Return a mask of the points inside at least one box (grown by ``slack``)."""
    inside = np.zeros(len(points), dtype=bool)
    for begin in range(0, len(points), 1000):
        block = points[begin:begin + 1000, None, :]
        inside[begin:begin + 1000] = (np.abs(block - centres[None]) <= half[None] + slack
                                      ).all(axis=2).any(axis=1)
    return inside


def surfaces_and_specks(seed=5):
    """Return noisy samples of a wall turned 0.4 rad about z, a level board and specks."""
    rng = np.random.default_rng(seed)
    u, v = (a.ravel() for a in np.meshgrid(np.arange(0.0, 0.6, 0.005),
                                           np.arange(0.0, 0.5, 0.005)))
    wall = np.stack([0.3 + u * np.cos(0.4), 0.1 + u * np.sin(0.4), v], axis=1)
    # Level with a cell face, so that the noise puts its points in two layers of cells.
    board = np.stack([u - 0.3, v - 0.6, np.full(u.size, 0.2)], axis=1)
    specks = rng.uniform(-0.9, 0.9, (300, 3))
    points = np.vstack([wall, board, specks])
    return points + rng.normal(0.0, 0.002, points.shape)


@pytest.mark.parametrize('tolerance', [0.0, 0.005, 0.02])
def test_point_boxes_hold_every_point_and_little_else(tolerance):
    """Every point is in a box; no box reaches past its cells' points by much more."""
    grid = VoxelGrid.about((0.0, 0.0, 0.0), 1.0, 0.02)
    points = surfaces_and_specks()
    flat, low, high = grid.occupied_bounds(*points.T, np.eye(4))
    margin = 0.003
    centres, half = merge_point_boxes(grid, flat, low, high, tolerance, margin)
    assert inside_any(points, centres, half).all()
    assert (half >= margin).all()
    # Samples of the boxes, shrunk by the margin: each near some cell's points' box.
    rng = np.random.default_rng(6)
    samples = (centres + (half - margin) * rng.uniform(-1.0, 1.0, (3, *half.shape))
               ).reshape(-1, 3)
    cell_centres, cell_half = 0.5 * (low + high), 0.5 * (high - low)
    assert inside_any(samples, cell_centres, cell_half, 2.0 * tolerance + 1e-9).all()
    if tolerance == 0.0:
        assert not inside_any(samples, cell_centres, cell_half, -0.001).all()


def test_a_board_across_two_cell_layers_stays_a_thin_slab():
    """A noisy level board on a cell face: few boxes, each as thin as the points' spread."""
    grid = VoxelGrid.about((0.0, 0.0, 0.0), 1.0, 0.02)
    rng = np.random.default_rng(7)
    u, v = (a.ravel() for a in np.meshgrid(np.arange(0.1, 0.5, 0.005),
                                           np.arange(0.1, 0.5, 0.005)))
    board = np.stack([u, v, np.full(u.size, 0.2)], axis=1)
    board += rng.normal(0.0, 0.002, board.shape)
    flat, low, high = grid.occupied_bounds(*board.T, np.eye(4))
    assert len(np.unique(grid.unravel(flat)[:, 2])) >= 2
    # A tolerance above the noise's spread across the board merges its cells' boxes.
    centres, half = merge_point_boxes(grid, flat, low, high, 0.01, 0.0)
    assert len(centres) < len(flat) / 10
    whole_cells, whole_half = merge_cells(grid, flat)
    assert 2.0 * whole_half[:, 2].max() >= 2 * grid.voxel_size
    spread = np.ptp(board[:, 2])
    assert (2.0 * half[:, 2] <= spread + 2 * grid.voxel_size / 10 + 1e-9).all()


def test_the_grid_turns_to_a_turned_wall_and_merges_it(panda_geometry):
    """A wall turned 0.4 rad: the grid turns with it, and its boxes are far fewer.

    Every point stays in a box (in the grid's frame, where the boxes are axis-aligned), and
    a yaw given is kept.
    """
    points = surfaces_and_specks()[:12000]  # the wall alone
    turned = CloudIntake(panda_geometry, 0.02, 0.0, reach=1.0)
    layer = turned.take(points, np.eye(4), None)
    assert abs(turned.grid_yaw - 0.4) < np.radians(0.5)
    level = CloudIntake(panda_geometry, 0.02, 0.0, reach=1.0, grid_yaw=0.0)
    assert len(layer.box_centres) < 0.5 * len(level.take(points, np.eye(4), None).box_centres)
    in_grid = points[np.linalg.norm(points, axis=1) < 1.0] @ layer.rotation  # within reach
    assert inside_any(in_grid, layer.box_centres @ layer.rotation, layer.box_half_extents).all()
    # The next cloud, its walls turned another way, is taken in the same cells.
    T_turned = pose_matrix((0.0, 0.0, 0.0), (0.0, 0.0, np.sin(0.15), np.cos(0.15)))
    np.testing.assert_allclose(turned.take(points, T_turned, None).rotation, layer.rotation)
    obstacle = layer.obstacles()[0]
    np.testing.assert_allclose(obstacle.T_world_obstacle[:3, :3], layer.rotation)


def test_the_grid_pose_is_found_whatever_the_turn():
    """The walls of a box turned by any yaw are found to within 0.75 degrees (modulo 90).

    The board's height is found as the level plane's, to within a bin.
    """
    rng = np.random.default_rng(9)
    u, v = (a.ravel() for a in np.meshgrid(np.arange(-0.3, 0.3, 0.005),
                                           np.arange(0.0, 0.4, 0.005)))
    walls = np.vstack([np.stack([u, np.full(u.size, 0.3), v], 1),
                       np.stack([np.full(u.size, -0.3), u, v], 1),
                       np.stack([u, v - 0.7, np.full(u.size, 0.1)], 1)])
    for yaw in rng.uniform(0.0, 2.0 * np.pi, 6):
        c, s_ = np.cos(yaw), np.sin(yaw)
        R = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])
        points = walls @ R.T + [0.5, 0.1, 0.0] + rng.normal(0.0, 0.002, walls.shape)
        found = grid_pose(*points.T, np.eye(4), 1.5)
        error = (found.yaw - yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4
        assert abs(error) < np.radians(0.75), (yaw, found)
        assert abs(found.planes[2] - 0.1) <= 0.003
    assert grid_pose(*np.full((3, 5), np.nan), np.eye(4), 1.0).yaw == 0.0


@pytest.mark.parametrize('name', ['point_margin', 'merge_tolerance'])
def test_bad_margins_are_refused(panda_geometry, name):
    """A negative or non-finite margin or tolerance is refused with a reason."""
    for value in (-0.001, float('nan')):
        with pytest.raises(InputError, match=name.replace('_', ' ')):
            CloudIntake(panda_geometry, **{name: value})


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
    robot_left = intake.occupied(on_links)
    assert not np.intersect1d(robot_left, layer.cells).size
    np.testing.assert_array_equal(np.intersect1d(intake.occupied(box), layer.cells),
                                  intake.occupied(box))
    assert len(kept) == len(intake.occupied(box))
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


@pytest.mark.parametrize('robot', ['two_link', 'panda'])
def test_self_filter_keeps_what_the_arm_was_brought_next_to(robot, request):
    """A cell the previous cloud held stays an obstacle when the arm comes within the padding.

    The arm turns about its first joint towards a ball, 5 mrad at a time, a cloud at each
    step, each taken with the one before. Wherever the arm is still free of the ball's boxes,
    every cell is kept, as a plan that stops there must see the ball it stopped beside; the
    filter without the previous cloud takes some of them for the arm. Once the arm is in the
    ball, the cells its links touch are the arm's.
    """
    model = request.getfixturevalue(f'{robot}_model')
    geometry = request.getfixturevalue(f'{robot}_geometry')
    q0 = np.array(PANDA_READY) if robot == 'panda' else np.array([0.3, 0.6])
    turn = np.zeros_like(q0)
    turn[0] = 1.0
    rng = np.random.default_rng(5)
    directions = rng.normal(size=(4000, 3))
    ball = model.link_pose_array(q0 + 0.6 * turn)[-1, :3, 3] + \
        0.05 * directions / np.linalg.norm(directions, axis=1)[:, None]
    points = ball.astype(np.float32)
    intake = CloudIntake(geometry, 0.02, 0.02)
    unfiltered = intake.take(points, np.eye(4), None)
    world = CollisionWorld(geometry, unfiltered.obstacles())
    previous, free_and_taken, touched = None, 0, False
    for angle in np.arange(0.0, 0.6, 0.005):
        q = q0 + angle * turn
        T_links = model.link_pose_array(q)
        layer = intake.take(points, np.eye(4), T_links, previous)
        if not world.in_collision(q):
            np.testing.assert_array_equal(layer.cells, unfiltered.cells, err_msg=f'{angle}')
            free_and_taken += intake.take(points, np.eye(4), T_links).removed_on_robot > 0
        else:
            touched |= layer.removed_on_robot > 0
        previous = layer
    assert free_and_taken >= 1 and touched


def test_self_filter_removes_the_resting_arm_cloud_after_cloud(panda_model, panda_geometry):
    """The arm's own points stay removed in every cloud while it stands still."""
    T_links = panda_model.link_pose_array(np.array(PANDA_READY))
    rng = np.random.default_rng(6)
    intake = CloudIntake(panda_geometry, 0.02, 0.02)
    previous = None
    for _ in range(3):
        on_links = robot_surface(panda_model, T_links, 20000)
        on_links = on_links + rng.normal(0.0, 0.002, on_links.shape)
        previous = intake.take(on_links.astype(np.float32), np.eye(4), T_links, previous)
        assert previous.removed_on_robot > 50 and not len(previous.cells)
