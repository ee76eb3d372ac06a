# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-export of the model package's RobotModel (removed at merge)."""

from .model.robot_model import RobotModel  # noqa: F401
