# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Remove the robot itself from a cloud: cells on or near its links at a configuration.

A depth camera sees the arm; left in the cloud, the arm would be an obstacle to itself. Cells
are screened per collision element by its bounding sphere, then by its cover spheres (their
union holds every triangle of the element); the cells they leave are measured against the
planes of the element's convex hull, as the cover spheres bulge centimetres past a link and
would take real obstacles next to it for the robot.
"""

import numpy as np
import trimesh

from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import load_convex_hull
from ..kernels.voxels import cells_on_robot


class SelfFilter:
    """The robot's shapes as the self filter tests them, prepared once per geometry."""

    def __init__(self, robot: RobotGeometry):
        """Take each mesh element's hull planes (in its link frame) from the robot."""
        self.robot = robot
        planes, counts = [], []
        for element in robot.model.collision_elements:
            if element.kind != 'mesh':
                counts.append(0)
                continue
            vertices, faces = load_convex_hull(element.mesh_path, tuple(element.mesh_scale))
            hull = trimesh.Trimesh(vertices, faces, process=False)
            T = element.T_link_geometry
            normals = hull.face_normals @ T[:3, :3].T
            points = vertices[faces[:, 0]] @ T[:3, :3].T + T[:3, 3]
            # Rows (n, -n·p): a point x is n·x - n·p past each face plane.
            planes.append(np.hstack([normals, -np.einsum('ij,ij->i', normals,
                                                         points)[:, None]]))
            counts.append(len(faces))
        self._planes = np.vstack(planes) if planes else np.zeros((0, 4))
        self._plane_counts = np.array(counts, dtype=np.int64)
        self._plane_starts = np.cumsum(self._plane_counts) - self._plane_counts
        self._plane_links = np.repeat(robot.element_links, self._plane_counts)
        # Each cover sphere's centre, where inside its element's hull, is the centre of a
        # sphere inside the hull as large as the centre's distance to the nearest face:
        # points within reach of it are on the robot without testing every face.
        self._cover_inner = np.zeros(len(robot.cover_radii))
        for e, count in enumerate(counts):
            if not count:
                continue
            rows = self._planes[self._plane_starts[e]:self._plane_starts[e] + count]
            first = robot.cover_starts[e]
            centres = robot.cover_centres[first:first + robot.cover_counts[e]]
            depth = -(centres @ rows[:, :3].T + rows[:, 3]).max(axis=1)
            self._cover_inner[first:first + len(centres)] = np.maximum(depth, 0.0)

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
        bounds = (T_elements[:, :3, :3] @ robot.element_centres[:, :, None])[:, :, 0] + \
            T_elements[:, :3, 3]
        T_covers = T_links[robot.cover_links]
        covers = (T_covers[:, :3, :3] @ robot.cover_centres[:, :, None])[:, :, 0] + \
            T_covers[:, :3, 3]
        T_planes = T_links[self._plane_links]
        normals = (T_planes[:, :3, :3] @ self._planes[:, :3, None])[:, :, 0]
        planes = np.hstack([normals, (self._planes[:, 3] - np.einsum(
            'ij,ij->i', normals, T_planes[:, :3, 3]))[:, None]])
        cells_on_robot(np.ascontiguousarray(centres, dtype=float), bounds, robot.element_radii,
                       covers, robot.cover_radii, self._cover_inner, robot.cover_starts,
                       robot.cover_counts,
                       planes, self._plane_starts, self._plane_counts, float(reach), on_robot)
        return on_robot
