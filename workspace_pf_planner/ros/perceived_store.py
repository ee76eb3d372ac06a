# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The obstacles the node plans around: its markers, and the newest point cloud's boxes.

``PerceivedStore`` is the marker store whose snapshots also hold the cloud layer's boxes, so
goals, replans and the re-check of a running trajectory see the cloud as they see markers.
``framed_resolver`` lets markers come in the world frame and static frames as well.
"""

from typing import List, Optional, Tuple

import numpy as np
from visualization_msgs.msg import Marker

from ..collision.shapes import Obstacle
from ..perception.frames import FrameTree
from ..perception.scene_inputs import CloudInputs
from .marker_obstacles import marker_name
from .obstacle_store import FrameResolver, MarkerError, ObstacleStore

# The cloud's boxes are named CLOUD_PREFIX/<i>: a marker namespace of that name is refused.
CLOUD_PREFIX = 'pointcloud'


class PerceivedStore(ObstacleStore):
    """The marker obstacles and the cloud's, in one snapshot. Used under the node's lock."""

    def __init__(self, cloud: CloudInputs, *args, **kwargs):
        """Hold no markers; ``cloud`` gives the newest cloud layer."""
        super().__init__(*args, **kwargs)
        self.cloud = cloud

    def apply(self, marker: Marker, now: float, resolve: FrameResolver) -> Optional[MarkerError]:
        """Apply a marker as ``ObstacleStore.apply``; the cloud's namespace is refused."""
        if marker.ns == CLOUD_PREFIX and marker.action == Marker.ADD:
            return MarkerError('name', f'marker {marker_name(marker)!r}: namespace '
                                       f'{CLOUD_PREFIX!r} holds the point cloud\'s obstacles; '
                                       'use another ns')
        return super().apply(marker, now, resolve)

    def snapshot(self, now: float, resolve: FrameResolver
                 ) -> Tuple[List[Obstacle], List[MarkerError]]:
        """Return the live marker obstacles and the cloud's boxes, and the markers dropped."""
        obstacles, errors = super().snapshot(now, resolve)
        return obstacles + list(self.cloud.obstacles(now)), errors


def framed_resolver(resolve: FrameResolver, frames: Optional[FrameTree]) -> FrameResolver:
    """Return ``resolve`` that also places the world frame and static frames.

    A static frame may hang on a robot link (a wrist camera): that link is placed by
    ``resolve`` at the current joint state.
    """
    if frames is None:
        return resolve

    def framed(frame: str) -> Optional[np.ndarray]:
        if frame != frames.planning_frame and frames.knows(frame):
            return frames.T_planning_frame(frame, resolve)
        return resolve(frame)

    framed.root_link = getattr(resolve, 'root_link', None)
    return framed
