# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of model.transforms: quaternions and poses become homogeneous transforms."""

import numpy as np
import pytest

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.model.transforms import pose_matrix, quaternion_to_matrix


def test_quaternion_about_z_turns_x_into_y_and_is_normalized():
    """Show a quarter turn about z, given unnormalized, maps x onto y and is a rotation."""
    c = np.cos(np.pi / 4)
    R = quaternion_to_matrix((0.0, 0.0, 2 * c, 2 * c))
    np.testing.assert_allclose(R @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


def test_pose_matrix_places_the_rotation_and_translation():
    """Show pose_matrix puts the position in the last column and rejects bad input."""
    T = pose_matrix((1.0, 2.0, 3.0))
    np.testing.assert_array_equal(T[:3, 3], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(T[:3, :3], np.eye(3))
    with pytest.raises(InputError):
        pose_matrix((0, 0, 0), (0, 0, 0, 0))
    with pytest.raises(InputError):
        pose_matrix((0, 0))
