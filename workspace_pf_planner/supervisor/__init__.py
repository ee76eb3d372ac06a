# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planner node's decisions in plain Python: no rclpy, tested without ``rclpy.init``.

- ``goal_state``: the words a goal's ``~/status`` says (``GoalState``).
- ``goals``: what one goal plans with (``Goal``), whether it may be planned now, why a plan
  stops, and what its result makes the node say.
- ``geometry_cache``: the planning geometry of a goal, and when the last one serves again.
- ``recheck``: the rest of a published trajectory against changed obstacles, and the one
  verdict of what to publish then (keep going, replan, stop).
- ``descriptions``: robot descriptions (URDF) and SRDFs into a model and disabled pairs.
- ``rate_limited_log``: each cause logged once, then with a count.

The ROS side (``workspace_pf_planner.ros``) converts messages and publishes what these decide.
"""
