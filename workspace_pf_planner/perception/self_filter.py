# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Remove the robot itself from a cloud: boxes on or near its links at a configuration.

A depth camera sees the arm; left in the cloud, the arm would be an obstacle to itself. Boxes
(each around the points of one cell) are screened per collision element by its bounding
sphere, then by its cover spheres (their union holds every triangle of the element); the boxes
they leave are measured against the planes of the element's convex hull (primitives: the box,
a prism around the cylinder), as the cover spheres bulge centimetres past a link and would
take real obstacles next to it for the robot.
"""

import math
from typing import Optional

import numpy as np
import trimesh

from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import load_convex_hull
from ..kernels.voxels import cells_on_robot


# Sides of the prism that stands for a cylinder (drawn around it, so it never holds less).
_CYLINDER_SIDES = 32


def _directions(count):
    """Return ``count`` unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    angle = math.pi * (1.0 + math.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(angle), r * np.sin(angle), z], axis=1)


_AROUND = _directions(64)


def _hull(element):
    """Return the (vertices, faces) of an element's convex hull, None for a sphere."""
    if element.kind == 'mesh':
        return load_convex_hull(element.mesh_path, tuple(element.mesh_scale))
    if element.kind == 'box':
        shape = trimesh.creation.box(extents=element.size)
    elif element.kind == 'cylinder':
        shape = trimesh.creation.cylinder(
            radius=element.radius / math.cos(math.pi / _CYLINDER_SIDES), height=element.length,
            sections=_CYLINDER_SIDES)
    else:
        return None  # its cover sphere is the sphere itself
    return np.asarray(shape.vertices, dtype=float), np.asarray(shape.faces, dtype=np.int64)


class SelfFilter:
    """The robot's shapes as the self filter tests them, prepared once per geometry."""

    def __init__(self, robot: RobotGeometry):
        """Take each element's hull planes (in its link frame) from the robot."""
        self.robot = robot
        planes, counts = [], []
        for element in robot.model.collision_elements:
            hull = _hull(element)
            if hull is None:
                counts.append(0)
                continue
            vertices, faces = hull
            T = element.T_link_geometry
            vertices = vertices @ T[:3, :3].T + T[:3, 3]
            # The faces' planes and supporting planes all around: past its faces' corners a
            # hull is farther than its faces' planes say, and the filter must not take
            # cells beyond the padding there.
            normals = np.vstack([trimesh.Trimesh(vertices, faces, process=False).face_normals,
                                 _AROUND])
            # Rows (n, -max n·v): a point x is n·x - max n·v past each plane.
            planes.append(np.hstack([normals, -(vertices @ normals.T).max(axis=0)[:, None]]))
            counts.append(len(normals))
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

    def on_robot(self, T_links: np.ndarray, centres: np.ndarray, reach: float,
                 half: Optional[np.ndarray] = None) -> np.ndarray:
        """Return a mask (K,) of the boxes that reach within ``reach`` of the robot's links.

        Args:
            T_links: (L, 4, 4) T_world_link at the configuration to filter at.
            centres: (K, 3) box centres in the planning frame [m].
            reach: [m] how far from the links a box counts as on the robot.
            half: (K, 3) the boxes' half extents along the planning frame's axes [m] (None:
                points).

        Returns:
            (K,) bool, True for boxes on or near the robot. Never False for a box with a
            point within ``reach`` of a link (mesh links: of its convex hull).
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
        half = np.zeros_like(centres, dtype=float) if half is None else half
        cells_on_robot(np.ascontiguousarray(centres, dtype=float),
                       np.ascontiguousarray(half, dtype=float), bounds, robot.element_radii,
                       covers, robot.cover_radii, self._cover_inner, robot.cover_starts,
                       robot.cover_counts,
                       planes, self._plane_starts, self._plane_counts, float(reach), on_robot)
        return on_robot
