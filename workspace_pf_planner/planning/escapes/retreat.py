# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The tool's straight retreat along its z axis: how a gripper leaves a shelf."""

from typing import List, Optional

import numpy as np

from ..control_points import ControlPoints
from ..motion_check import MotionChecker
from .tool_line import tool_line


def retreat(motion: MotionChecker, tool: Optional[ControlPoints], q0: np.ndarray,
            distance: float) -> List[np.ndarray]:
    """Return configurations moving the tool straight back along its z axis from ``q0``.

    The tool is the link of the last attractive control point (the TCP in the shipped
    configurations, whose z axis points out of the gripper); all its attractive points
    move by the same translation (``tool_line``'s checked steps), so it keeps its
    orientation. From a shelf goal the tree's random extensions rarely get out, while a
    straight retreat usually does.
    """
    if distance <= 0.0 or tool is None:
        return [np.asarray(q0, float)]
    back = -motion.model.link_pose_array(q0)[tool.links[0], :3, 2]
    return tool_line(motion, q0, tool, back, distance)
