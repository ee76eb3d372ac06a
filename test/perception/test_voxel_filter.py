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
    cells, _, _ = grid.occupied_bounds(x, y, z, T)
    # (0.05, 0.05) turned a quarter about z and moved by 0.5 along x is (0.45, 0.05).
    np.testing.assert_array_equal(grid.unravel(cells), [[4, 0, 0]])
    centres = voxel_downsample(points[:1], grid)
    np.testing.assert_allclose(centres, [[0.05, 0.05, 0.05]])


def test_scratch_is_left_clear_for_the_next_cloud():
    """A reused scratch gives the second cloud only its own cells."""
    grid = VoxelGrid((0.0, 0.0, 0.0), 0.1, (10, 10, 10))
    scratch = grid.bounds_scratch()
    first = np.array([[0.05, 0.05, 0.05]])
    second = np.array([[0.95, 0.95, 0.95]])
    grid.occupied_bounds(*first.T, np.eye(4), scratch)
    assert not scratch[0].any()
    np.testing.assert_array_equal(grid.occupied_bounds(*second.T, np.eye(4), scratch)[0], [999])


@pytest.mark.parametrize('size', [0.0, -0.1, float('nan')])
def test_bad_voxel_sizes_are_refused(size):
    """A voxel size that is not a positive finite number is refused with a reason."""
    with pytest.raises(InputError, match='voxel size'):
        VoxelGrid.about((0.0, 0.0, 0.0), 1.0, size)


def test_huge_grids_are_refused():
    """A grid too fine for its extent is refused instead of allocating gigabytes."""
    with pytest.raises(InputError, match='larger voxel size'):
        VoxelGrid.about((0.0, 0.0, 0.0), 2.0, 0.001)


def test_cell_bounds_hold_the_points_to_a_slice():
    """Each cell's box holds its points and reaches at most a tenth of a cell past them."""
    grid = VoxelGrid.about((0.0, 0.0, 0.0), 1.0, 0.05)
    points = np.random.default_rng(4).uniform(-1.2, 1.2, (20000, 3))
    points[::9] = np.nan
    scratch = grid.bounds_scratch()
    flat, low, high = grid.occupied_bounds(*points.T, np.eye(4), scratch)
    assert not scratch[0].any()
    index = np.floor((points - np.array(grid.origin)) / grid.voxel_size)
    inside = np.isfinite(points).all(axis=1)
    inside[inside] = ((index[inside] >= 0) & (index[inside] < grid.shape)).all(axis=1)
    cell = np.ravel_multi_index(index[inside].astype(int).T, grid.shape)
    np.testing.assert_array_equal(flat, np.unique(cell))
    held = points[inside]
    slot = np.searchsorted(flat, cell)
    assert (held >= low[slot] - 1e-12).all() and (held <= high[slot] + 1e-12).all()
    order = np.argsort(slot, kind='stable')
    starts = np.flatnonzero(np.r_[True, np.diff(slot[order]) != 0])
    least = np.minimum.reduceat(held[order], starts, axis=0)
    greatest = np.maximum.reduceat(held[order], starts, axis=0)
    slice_size = grid.voxel_size / 10
    assert (least - low <= slice_size + 1e-12).all()
    assert (high - greatest <= slice_size + 1e-12).all()
    # The boxes stay inside their cells.
    corner = grid.centres(flat) - 0.5 * grid.voxel_size
    assert (low >= corner - 1e-12).all() and (high <= corner + grid.voxel_size + 1e-12).all()


def test_trimmed_bounds_leave_out_only_thin_tails():
    """With ``trim``, an end slice of one or two points beside a fuller one is left out.

    Per cell and axis, the trimmed box is the untrimmed one less exactly those end slices
    (counted here point by point); every point stays within a slice of its box, and on a
    dense noisy board most cells lose a tail across it.
    """
    grid = VoxelGrid.about((0.0, 0.0, 0.0), 1.0, 0.02)
    rng = np.random.default_rng(8)
    u, v = (a.ravel() for a in np.meshgrid(np.arange(0.1, 0.4, 0.002),
                                           np.arange(0.1, 0.4, 0.002)))
    points = np.stack([u, v, np.full(u.size, 0.21)], axis=1) + rng.normal(0, 0.002, (u.size, 3))
    flat, low, high = grid.occupied_bounds(*points.T, np.eye(4))
    trimmed_flat, trimmed_low, trimmed_high = grid.occupied_bounds(*points.T, np.eye(4),
                                                                   trim=True)
    np.testing.assert_array_equal(trimmed_flat, flat)
    slice_size = grid.voxel_size / 10
    index = np.floor((points - np.array(grid.origin)) / grid.voxel_size).astype(int)
    slot = np.searchsorted(flat, np.ravel_multi_index(index.T, grid.shape))
    slices = np.minimum(((points - np.array(grid.origin)) / slice_size).astype(int)
                        - 10 * index, 9)
    counts = np.zeros((len(flat), 3, 10), dtype=int)
    for a in range(3):
        np.add.at(counts, (slot, a, slices[:, a]), 1)
    first = np.argmax(counts > 0, axis=2)
    last = 9 - np.argmax(counts[:, :, ::-1] > 0, axis=2)
    at = np.take_along_axis
    thin_first = (first < last) & (at(counts, first[..., None], 2)[..., 0] < 3) & \
        (at(counts, np.minimum(first + 1, 9)[..., None], 2)[..., 0] >= 3)
    thin_last = (first < last) & (at(counts, last[..., None], 2)[..., 0] < 3) & \
        (at(counts, np.maximum(last - 1, 0)[..., None], 2)[..., 0] >= 3)
    np.testing.assert_allclose(trimmed_low - low, thin_first * slice_size, atol=1e-12)
    np.testing.assert_allclose(high - trimmed_high, thin_last * slice_size, atol=1e-12)
    assert (points >= trimmed_low[slot] - slice_size - 1e-12).all()
    assert (points <= trimmed_high[slot] + slice_size + 1e-12).all()
    assert np.mean(thin_first[:, 2] | thin_last[:, 2]) > 0.5
