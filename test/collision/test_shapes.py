# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of collision.shapes: obstacles are validated and name themselves."""

import pytest

from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.exceptions import InputError, ResourceError
from workspace_pf_planner.model.transforms import pose_matrix


def test_obstacle_validation_names_the_obstacle(tmp_path):
    """Show bad shapes, poses and missing mesh files are rejected with the obstacle's name."""
    with pytest.raises(InputError, match='crate'):
        Obstacle('crate', 'box', size=(0.1, -0.2, 0.1))
    with pytest.raises(InputError, match='crate'):
        Obstacle('crate', 'box', size=(0.1, float('nan'), 0.1))
    with pytest.raises(InputError, match='blob'):
        Obstacle('blob', 'cone', radius=0.1)
    with pytest.raises(InputError, match='ball'):
        Obstacle('ball', 'sphere', radius=0.0)
    with pytest.raises(ResourceError, match='part'):
        Obstacle('part', 'mesh', mesh_path=str(tmp_path / 'missing.stl'))
    with pytest.raises(InputError):
        pose_matrix((0, 0, 0), (0, 0, 0, 0))
    with pytest.raises(InputError):
        pose_matrix((0, float('inf'), 0))


def test_duplicate_obstacle_names_rejected(two_link_geometry):
    """Show two obstacles with one name are rejected, naming it."""
    ball = Obstacle('ball', 'sphere', pose_matrix((1, 1, 0)), radius=0.1)
    with pytest.raises(InputError, match='ball'):
        CollisionWorld(two_link_geometry, [ball, ball])
