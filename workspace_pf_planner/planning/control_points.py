# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Control points on the robot: attractive ones pulled to the goal, fixed repulsive ones."""

from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from ..params import PlannerParameters
from ..model.robot_model import RobotModel


@dataclass(frozen=True)
class ControlPoints:
    """Control points on the robot: link indices, points in link frames and gains."""

    links: np.ndarray  # (P,) int
    points: np.ndarray  # (P, 3) [m], in the link frames
    gains: np.ndarray  # (P,)

    def positions(self, T_links: np.ndarray) -> np.ndarray:
        """Return the points in the world frame, shape (P, 3), given link poses (L, 4, 4)."""
        T = T_links[self.links]
        return (T[:, :3, :3] @ self.points[:, :, None])[:, :, 0] + T[:, :3, 3]


def default_attractive_links(model: RobotModel) -> List[str]:
    """Return the child links of the planned joints, then tool frames fixed below the last.

    Points that no planned joint moves (on the first joint's axis, for instance) are dropped
    by ``attractive_control_points``.
    """
    links = []
    for joint in model.joint_names:
        link = model.child_link(joint)
        if link not in links:
            links.append(link)
    if links:
        links.extend(link for link in model.fixed_descendants(links[-1]) if link not in links)
    return links


def attractive_control_points(model: RobotModel, params: PlannerParameters) -> ControlPoints:
    """Return the attractive control points the parameters ask for (or the defaults)."""
    links = list(params.attractive_links) or default_attractive_links(model)
    offsets = (np.array(params.attractive_offsets).reshape(-1, 3) if params.attractive_offsets
               else np.zeros((len(links), 3)))
    gains = (np.array(params.attractive_gains) if params.attractive_gains
             else np.full(len(links), params.attractive_gain))
    indices = np.array([model.link_index(link) for link in links], dtype=int)
    if not params.attractive_links:
        # Keep default points that the planned joints move (at a generic configuration).
        rng = np.random.default_rng(0)
        low, high = model.sampling_bounds()
        q = rng.uniform(low, high)
        T = model.link_pose_array(q)
        p = np.einsum('pij,pj->pi', T[indices, :3, :3], offsets) + T[indices, :3, 3]
        J = model.points_jacobians(q, indices, p)
        keep = np.abs(J).reshape(len(indices), -1).max(axis=1) > 1e-9
        indices, offsets, gains = indices[keep], offsets[keep], gains[keep]
    return ControlPoints(indices, offsets, gains)


def repulsive_control_points(model: RobotModel, params: PlannerParameters) -> ControlPoints:
    """Return the fixed repulsive control points (in addition to the floating ones)."""
    links = list(params.repulsive_links)
    offsets = (np.array(params.repulsive_offsets).reshape(-1, 3) if params.repulsive_offsets
               else np.zeros((len(links), 3)))
    indices = np.array([model.link_index(link) for link in links], dtype=int)
    return ControlPoints(indices, offsets, np.full(len(links), params.repulsive_gain))


def tool_control_points(model: RobotModel, params: PlannerParameters
                        ) -> Optional[ControlPoints]:
    """Return the attractive points on the tool (the link of the last one), or None.

    The escapes' retreat and lift move them; None without attractive points.
    """
    points = attractive_control_points(model, params)
    on_tool = points.links == points.links[-1] if len(points.links) else None
    return None if on_tool is None else ControlPoints(
        points.links[on_tool], points.points[on_tool], points.gains[on_tool])
