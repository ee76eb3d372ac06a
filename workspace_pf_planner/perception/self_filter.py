# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Remove the robot itself from a cloud: cells on or near its links at a configuration.

A depth camera sees the arm; left in the cloud, the arm would be an obstacle to itself. Cells
are screened per collision element by its bounding sphere, then by its cover spheres (their
union holds every triangle of the element); the cells they leave are measured against the
planes of the element's convex hull, as the cover spheres bulge centimetres past a link and
would take real obstacles next to it for the robot.
"""

from typing import List, Optional

import numpy as np
import trimesh

from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import load_convex_hull


class SelfFilter:
    """The robot's shapes as the self filter tests them, prepared once per geometry."""

    def __init__(self, robot: RobotGeometry):
        """Take each mesh element's hull planes (in its link frame) from the robot."""
        self.robot = robot
        self._planes: List[Optional[np.ndarray]] = []
        for element in robot.model.collision_elements:
            if element.kind != 'mesh':
                self._planes.append(None)
                continue
            vertices, faces = load_convex_hull(element.mesh_path, tuple(element.mesh_scale))
            hull = trimesh.Trimesh(vertices, faces, process=False)
            T = element.T_link_geometry
            normals = hull.face_normals @ T[:3, :3].T
            points = vertices[faces[:, 0]] @ T[:3, :3].T + T[:3, 3]
            # Rows (n, -n·p): a point x is n·x - n·p past each face plane.
            self._planes.append(np.hstack([normals, -np.einsum('ij,ij->i', normals,
                                                               points)[:, None]]))

    def on_robot(self, T_links: np.ndarray, centres: np.ndarray, reach: float) -> np.ndarray:
        """Return a mask (K,) of points within ``reach`` of the robot's links.

        Args:
            T_links: (L, 4, 4) T_world_link at the configuration to filter at.
            centres: (K, 3) points (cell centres) in the planning frame [m].
            reach: [m] how far from the links a point counts as on the robot (for cells, the
                padding plus a cell's half diagonal, so that every cell holding a point
                within the padding goes).

        Returns:
            (K,) bool, True for points on or near the robot. Never False for a point within
            ``reach`` of a link (mesh links: of its convex hull).
        """
        robot = self.robot
        on_robot = np.zeros(len(centres), dtype=bool)
        if not len(centres) or not len(robot.element_links):
            return on_robot
        T_elements = T_links[robot.element_links]
        bound_centres = (T_elements[:, :3, :3] @ robot.element_centres[:, :, None])[:, :, 0] \
            + T_elements[:, :3, 3]
        for e in range(len(robot.element_links)):
            offset = centres - bound_centres[e]
            near = np.flatnonzero(np.einsum('ij,ij->i', offset, offset)
                                  <= (robot.element_radii[e] + reach) ** 2)
            if not len(near):
                continue
            start, count = robot.cover_starts[e], robot.cover_counts[e]
            T = T_links[robot.cover_links[start]]
            covers = (T[:3, :3] @ robot.cover_centres[start:start + count].T).T + T[:3, 3]
            gap = np.linalg.norm(centres[near, None, :] - covers[None], axis=2) - \
                robot.cover_radii[start:start + count][None]
            near = near[(gap <= reach).any(axis=1)]
            planes = self._planes[e]
            if planes is not None and len(near):
                # The largest plane distance is a lower bound of the distance to the hull
                # (exact inside it and in front of a face).
                local = (centres[near] - T[:3, 3]) @ T[:3, :3]
                past = local @ planes[:, :3].T + planes[:, 3]
                near = near[past.max(axis=1) <= reach]
            on_robot[near] = True
        return on_robot
