# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The robot: its URDF parsed into a frozen kinematic tree, and the kinematics queries on it."""
