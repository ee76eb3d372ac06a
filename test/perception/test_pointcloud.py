# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of reading PointCloud2 bytes into points."""

import numpy as np
import pytest
from sensor_msgs.msg import PointField

from cloud_helpers import cloud_message
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.perception.pointcloud import (cloud_fields, cloud_xyz,
                                                        CloudFormatError)

POINTS = np.random.default_rng(0).uniform(-1.0, 1.0, (37, 3))


def test_unorganized_cloud_gives_its_points():
    """An unorganized float32 cloud gives its points, in order, to float32 precision."""
    points = cloud_xyz(cloud_message(POINTS))
    assert points.dtype == np.float32 and points.shape == (37, 3)
    np.testing.assert_allclose(points, POINTS, atol=1e-6)


def test_organized_cloud_with_padded_rows_skips_nans():
    """An organized cloud with padded rows gives every finite point, its NaN holes skipped."""
    points = POINTS.copy()
    points[[3, 10, 20]] = np.nan
    message = cloud_message(points, width=8, row_padding=12)
    assert message.height == 5
    taken = cloud_xyz(message)
    finite = np.isfinite(points).all(axis=1)
    np.testing.assert_allclose(taken, points[finite], atol=1e-6)


def test_fields_found_by_name_at_any_offset_and_step():
    """Fields out of order, at odd offsets, in a 28-byte float64 point, are found by name."""
    message = cloud_message(POINTS, point_step=28, offsets=(20, 4, 12),
                            datatype=PointField.FLOAT64, order=('z', 'x', 'y'))
    taken = cloud_xyz(message)
    np.testing.assert_allclose(taken, POINTS[:, [1, 2, 0]], atol=1e-6)


def test_big_endian_cloud_reads_the_same():
    """A big-endian cloud gives the same points as a little-endian one."""
    taken = cloud_xyz(cloud_message(POINTS, big_endian=True))
    np.testing.assert_allclose(taken, POINTS, atol=1e-6)


def test_fields_are_views_with_nans_kept():
    """cloud_fields gives one value per point, NaNs included, without copying the bytes."""
    points = POINTS.copy()
    points[5] = np.nan
    x, y, z = cloud_fields(cloud_message(points))
    assert len(x) == 37 and np.isnan(x[5])
    assert not x.flags.owndata


def test_empty_cloud_gives_no_points():
    """A cloud of no points gives an empty (0, 3) array."""
    message = cloud_message(np.zeros((0, 3)))
    message.width = 0
    assert cloud_xyz(message).shape == (0, 3)


@pytest.mark.parametrize('change, words', [
    (lambda m: setattr(m, 'fields', m.fields[:2]), 'no field'),
    (lambda m: setattr(m, 'data', m.data[:-1]), 'bytes'),
    (lambda m: setattr(m, 'point_step', 8), 'does not fit'),
    (lambda m: setattr(m, 'point_step', 0), 'point_step'),
    (lambda m: setattr(m.fields[0], 'datatype', PointField.UINT16), 'FLOAT32 or FLOAT64'),
    (lambda m: setattr(m, 'height', 2) or setattr(m, 'row_step', 10), 'row_step'),
])
def test_malformed_clouds_are_refused_with_a_reason(change, words):
    """A cloud whose header and bytes disagree is refused with an InputError saying why."""
    message = cloud_message(POINTS)
    change(message)
    with pytest.raises(CloudFormatError, match=words) as caught:
        cloud_xyz(message)
    assert isinstance(caught.value, InputError)


def test_too_large_cloud_is_refused():
    """A cloud announcing more points than the limit is refused before reading its bytes."""
    with pytest.raises(CloudFormatError, match='more than'):
        cloud_xyz(cloud_message(POINTS), max_points=10)
