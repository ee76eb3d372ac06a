# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The world as sensors see it: point clouds as an obstacle layer, and sensor frames.

No rclpy import: a ``sensor_msgs/PointCloud2`` is read through its attributes, so any object
with the same fields (a message, a test's stand-in built from bytes) is taken.
"""
