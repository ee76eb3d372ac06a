# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The newest point cloud as the node holds it: taken, refused with a reason, or expired.

rclpy-free: the node's callback hands the message, the robot's link poses and the time; a
goal asks for the obstacles. Each cloud replaces the previous one; with a persistence, a layer
older than it is dropped (the camera stopped). Its obstacles are built once per layer, when a
goal first asks, not at the camera's rate.
"""

from typing import Callable, Optional, Tuple

import numpy as np

from ..collision.shapes import Obstacle
from ..exceptions import InputError
from .cloud_layer import CloudIntake, CloudLayer
from .frames import FrameTree
from .pointcloud import cloud_fields, MAX_POINTS


class CloudBuffer:
    """The newest cloud layer of one robot, in the planning frame."""

    def __init__(self, intake: CloudIntake, frames: FrameTree, persistence: float = 0.0,
                 max_points: int = MAX_POINTS, prefix: str = 'pointcloud'):
        """Hold no layer yet.

        Args:
            intake: the robot's cloud intake (voxel size, self filter padding).
            frames: the frames clouds may come in.
            persistence: [s] a layer older than this is dropped; <= 0: kept until the next.
            max_points: clouds announcing more points are refused.
            prefix: the obstacles' name prefix.
        """
        self.intake = intake
        self.frames = frames
        self.persistence = float(persistence)
        self.max_points = int(max_points)
        self.prefix = prefix
        # (layer, taken at [s], its obstacles once built), replaced whole.
        self._current: Tuple[Optional[CloudLayer], float, Optional[Tuple[Obstacle, ...]]] = \
            (None, 0.0, None)

    def take(self, cloud, now: float, T_links: Optional[np.ndarray],
             link_index: Callable[[str], Optional[int]]) -> Optional[str]:
        """Take a PointCloud2 as the newest layer; return None, or why it was refused.

        Args:
            cloud: a ``sensor_msgs/PointCloud2`` (its ``header.frame_id`` names its frame).
            now: [s] the time it arrived (any clock, the same as ``obstacles``').
            T_links: (L, 4, 4) the robot's link poses for the self filter and link frames
                (None: no state yet, no self filter).
            link_index: a robot link's index, or None for a name that is not a link.
        """
        frame = cloud.header.frame_id

        def link_pose(name):
            index = link_index(name)
            return None if index is None or T_links is None else T_links[index]
        T_planning_cloud = self.frames.T_planning_frame(frame, link_pose)
        if T_planning_cloud is None:
            return (f'point cloud in unknown frame {frame!r} (known: the planning frame, '
                    f'world_frame, static_frames and robot links)')
        try:
            layer = self.layer_from(cloud, T_planning_cloud, T_links)
        except InputError as error:
            return str(error)
        self.put(layer, now)
        return None

    def layer_from(self, cloud, T_planning_cloud: np.ndarray,
                   T_links: Optional[np.ndarray]) -> CloudLayer:
        """Return the layer of a PointCloud2 whose frame is placed, without keeping it.

        The newest layer is the previous one of its self filter (``CloudIntake.take``).

        Args:
            cloud: a ``sensor_msgs/PointCloud2``.
            T_planning_cloud: (4, 4) its frame in the planning frame.
            T_links: (L, 4, 4) link poses for the self filter (None: no self filter).

        Raises:
            InputError: a malformed cloud, or one of more than ``max_points`` points.
        """
        return self.intake.take(cloud_fields(cloud, self.max_points), T_planning_cloud,
                                T_links, self._current[0])

    def put(self, layer: CloudLayer, now: float) -> None:
        """Make ``layer``, taken at ``now`` [s], the newest: one assignment, for readers."""
        self._current = (layer, float(now), None)

    def layer(self, now: float) -> Optional[CloudLayer]:
        """Return the newest layer, or None when there is none or it expired at ``now``."""
        layer, taken_at, _ = current = self._current
        if layer is not None and self.persistence > 0.0 and now - taken_at > self.persistence:
            if self._current is current:
                self._current = (None, 0.0, None)
            return None
        return layer

    def obstacles(self, now: float) -> Tuple[Obstacle, ...]:
        """Return the merged boxes of the newest layer as obstacles, built once per layer."""
        current = self._current
        layer = self.layer(now)
        if layer is None or layer is not current[0]:
            return ()
        if current[2] is None:
            obstacles = layer.obstacles(self.prefix)
            if self._current is current:
                self._current = (layer, current[1], obstacles)
            return obstacles
        return current[2]
