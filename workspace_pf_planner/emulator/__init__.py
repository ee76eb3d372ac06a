# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""An emulator of the Jazzy joint_trajectory_controller: its rules (no rclpy) and a node."""
