# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-exports of the model package's names (removed at merge)."""

from .model.robot_model import RobotModel  # noqa: F401
from .model.urdf_parser import CollisionElement  # noqa: F401
