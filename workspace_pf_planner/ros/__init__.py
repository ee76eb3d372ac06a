# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planner as a ROS 2 node: message conversions, marker obstacles, the node's wiring.

Every module here imports message types; the node's decisions live in
``workspace_pf_planner.supervisor`` and the planning in the core, neither of which imports rclpy.
"""
