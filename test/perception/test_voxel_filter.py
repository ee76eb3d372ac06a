# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of the dense-grid voxel filter."""

import numpy as np
import pytest

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.perception.voxel_filter import voxel_downsample, VoxelGrid


def test_occupied_cells_match_a_key_hash():
    """The occupied cells are exactly np.unique of the points' floor indices inside the grid."""
    grid = VoxelGrid.about((0.0, 0.0, 0.0), 1.0, 0.05)
    points = np.random.default_rng(1).uniform(-1.3, 1.3, (20000, 3)).astype(np.float32)
    index = np.floor((points - np.array(grid.origin)) / grid.voxel_size).astype(int)
    inside = ((index >= 0) & (index < np.array(grid.shape))).all(axis=1)
    expected = np.unique(np.ravel_multi_index(index[inside].T, grid.shape))
    np.testing.assert_array_equal(grid.occupied(points), expected)


def test_transform_nans_and_points_outside_are_handled():
    """Points are moved by the transform first; NaNs and points off the grid are skipped."""
    grid = VoxelGrid((0.0, 0.0, 0.0), 0.1, (10, 10, 10))
    points = np.array([[0.05, 0.05, 0.05], [np.nan, 0.5, 0.5], [2.0, 0.5, 0.5],
                       [-0.01, 0.5, 0.5]])
    T = pose_matrix([0.5, 0.0, 0.0], [0.0, 0.0, 0.7071068, 0.7071068])
    x, y, z = points.T
    cells = grid.occupied_fields(x, y, z, T)
    # (0.05, 0.05) turned a quarter about z and moved by 0.5 along x is (0.45, 0.05).
    np.testing.assert_array_equal(grid.unravel(cells), [[4, 0, 0]])
    centres = voxel_downsample(points[:1], grid)
    np.testing.assert_allclose(centres, [[0.05, 0.05, 0.05]])


def test_scratch_is_left_clear_for_the_next_cloud():
    """A reused scratch gives the second cloud only its own cells."""
    grid = VoxelGrid((0.0, 0.0, 0.0), 0.1, (10, 10, 10))
    scratch = grid.scratch()
    first = np.array([[0.05, 0.05, 0.05]])
    second = np.array([[0.95, 0.95, 0.95]])
    grid.occupied_fields(*first.T, np.eye(4), scratch)
    assert not scratch[0].any()
    np.testing.assert_array_equal(grid.occupied_fields(*second.T, np.eye(4), scratch), [999])


@pytest.mark.parametrize('size', [0.0, -0.1, float('nan')])
def test_bad_voxel_sizes_are_refused(size):
    """A voxel size that is not a positive finite number is refused with a reason."""
    with pytest.raises(InputError, match='voxel size'):
        VoxelGrid.about((0.0, 0.0, 0.0), 1.0, size)


def test_huge_grids_are_refused():
    """A grid too fine for its extent is refused instead of allocating gigabytes."""
    with pytest.raises(InputError, match='larger voxel size'):
        VoxelGrid.about((0.0, 0.0, 0.0), 2.0, 0.001)
