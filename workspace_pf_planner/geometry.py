# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-exports of the collision and model packages' names (removed at merge)."""

from .collision.distances import away, MESH_SEARCH_MARGIN  # noqa: F401
from .collision.robot_geometry import RobotGeometry  # noqa: F401
from .collision.shapes import load_mesh, Obstacle, OBSTACLE_KINDS  # noqa: F401
from .collision.world import CollisionWorld  # noqa: F401
from .model.srdf import parse_srdf_disabled_pairs  # noqa: F401
from .model.transforms import pose_matrix  # noqa: F401
