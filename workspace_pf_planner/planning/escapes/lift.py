# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The lift out of a blocked goal: the tool up, then back toward the base."""

from typing import List, Optional

import numpy as np

from ..control_points import ControlPoints
from ..field import PotentialField
from ..motion_check import MotionChecker
from .tool_line import tool_line

# Influence distance of the repulsion the arm's free joints follow during the lift [m].
LIFT_INFLUENCE = 0.1


def lift(motion: MotionChecker, tool_points: Optional[ControlPoints], q0: np.ndarray
         ) -> List[np.ndarray]:
    """Return configurations lifting the tool straight up from ``q0``, then toward the base.

    The tool point (the first of ``tool_points``: the TCP in the shipped configurations)
    rises by ``goal_retreat_distance``, then moves horizontally toward the base's vertical
    axis by 1.5 times that, in ``tool_line``'s checked steps that end at the first blocked
    one. Only the point's position is prescribed: the remaining degrees of freedom follow the
    repulsive field (ρ0 = ``LIFT_INFLUENCE``), projected into the null space of the point's
    Jacobian. This gets a hand out of a cage where every straight retreat is blocked within
    a few centimetres; larger null-space steps contort the arm.
    """
    model, params = motion.model, motion.params
    if tool_points is None:
        return [np.asarray(q0, float)]
    points = tool_points
    tool = ControlPoints(points.links[:1], points.points[:1], points.gains[:1])
    repulsion = PotentialField(motion.world, params.replace(
        attractive_gain=0.0, joint_attraction_gain=0.0, goal_influence_scaling=False,
        influence_distance=LIFT_INFLUENCE), q0)  # only its repulsion is used
    up = tool_line(motion, q0, tool, np.array([0.0, 0.0, 1.0]), params.goal_retreat_distance,
                   repulsion)
    p = tool.positions(model.link_pose_array(up[-1]))[0]
    horizontal = np.array([-p[0], -p[1], 0.0])
    if np.linalg.norm(horizontal) < 1e-6:
        return up
    back = tool_line(motion, up[-1], tool, horizontal / np.linalg.norm(horizontal),
                     1.5 * params.goal_retreat_distance, repulsion)
    return up + back[1:]
