# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-export of the modules of ``workspace_pf_planner.ros`` under the old name."""

from .ros.conversions import (  # noqa: F401
    duration_to_seconds, goal_configuration, joint_state_positions,
    LEVEL_ERROR, LEVEL_OK, LEVEL_WARN, MAX_JOINTS, merge_joint_state, pose_to_matrix,
    seconds_to_duration, status_to_msg, status_values, trajectory_to_msg)
from .ros.marker_obstacles import (  # noqa: F401
    MARKER_TYPE_NAMES, marker_content, marker_name, marker_to_obstacles, MAX_LIST_POINTS,
    OBSTACLE_MARKER_TYPES, place_obstacle, write_triangle_stl)
from .ros.mesh_policy import (  # noqa: F401
    MAX_MESH_FILE_SIZE, MAX_TRIANGLES, MeshLimits, resolve_marker_mesh)
from .ros.obstacle_store import (  # noqa: F401
    frame_resolver, FrameResolver, MarkerError, ObstacleStore)
from .ros.visualization import (  # noqa: F401
    obstacle_to_marker, obstacles_to_marker_array, plan_markers, start_forces)
