# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Workspace potential-field motion planning for robot arms.

The numerical core (this package without ``ros``, ``emulator`` and ``demo``) imports no ROS
module: the node, the offline command and the tests all call the same functions.
"""

__version__ = '0.1.0'
