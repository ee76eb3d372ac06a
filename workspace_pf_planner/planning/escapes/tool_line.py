# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Moving the tool's points along a straight workspace line, 1 cm at a time."""

from typing import List, Optional

import numpy as np

from ..control_points import ControlPoints
from ..field import PotentialField
from ..motion_check import MotionChecker

# Step of the tool along its line [m].
TOOL_STEP = 0.01
# Null-space motion per step that follows the repulsion, when there is one [rad].
NULL_STEP = 0.03


def tool_line(motion: MotionChecker, q0: np.ndarray, tool: ControlPoints,
              direction: np.ndarray, distance: float,
              repulsion: Optional[PotentialField] = None) -> List[np.ndarray]:
    """Return configurations moving ``tool``'s points together along ``direction`` from ``q0``.

    Steps of ``TOOL_STEP`` (least squares on the points' Jacobians), each checked by the
    search's motion check, end at ``distance``, at the first blocked step or where the points
    stray 5 mm from the line. With a ``repulsion`` field, the arm's remaining freedom also
    follows its torque, projected into the null space of the points' Jacobian, by
    ``NULL_STEP`` per step.
    """
    model = motion.model
    path = [np.asarray(q0, float)]
    start = current = tool.positions(model.link_pose_array(path[0]))
    coarse = motion.search_resolution
    for k in range(1, int(round(distance / TOOL_STEP)) + 1):
        q = path[-1]
        target = start + direction * (k * TOOL_STEP)
        jacobian = model.points_jacobians(q, tool.links, current).reshape(-1, model.dof)
        step = np.linalg.lstsq(jacobian, (target - current).reshape(-1), rcond=None)[0]
        if repulsion is not None:
            push = repulsion.evaluate(q)[0]
            push = push - np.linalg.lstsq(jacobian, jacobian @ push, rcond=None)[0]
            size = float(np.linalg.norm(push))
            if size > 1e-12:
                step = step + (NULL_STEP / size) * push
        q_next = np.clip(q + step, model.lower_limits, model.upper_limits)
        current = tool.positions(model.link_pose_array(q_next))
        if np.abs(current - target).max() > 0.005 or \
                not motion.search_motion_valid(q, q_next, coarse):
            break
        path.append(q_next)
    return path
