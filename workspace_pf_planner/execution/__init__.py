# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Execution on a trajectory controller: interpolation, timing, stops, monitoring (no rclpy)."""
