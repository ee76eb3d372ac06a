# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Markers of what the node perceives: the filtered cloud's cells and the held objects."""

import dataclasses
from typing import Optional

from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import Point, Vector3
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from ..model.robot_model import RobotModel
from ..perception.cloud_layer import CloudLayer
from .visualization import obstacle_to_marker

_CLOUD_COLOR = ColorRGBA(r=0.3, g=0.6, b=0.9, a=0.5)
_HELD_COLOR = ColorRGBA(r=0.9, g=0.8, b=0.1, a=0.8)


def cloud_marker(layer: Optional[CloudLayer], frame_id: str, stamp: Optional[TimeMsg] = None,
                 ns: str = 'pointcloud') -> Marker:
    """Return one CUBE_LIST of the layer's kept cells (a DELETE when there is no layer)."""
    marker = Marker(ns=ns, id=0)
    marker.header = Header(stamp=stamp or TimeMsg(), frame_id=frame_id)
    if layer is None:
        marker.action = Marker.DELETE
        return marker
    marker.action, marker.type = Marker.ADD, Marker.CUBE_LIST
    marker.pose.orientation.w = 1.0
    size = float(layer.grid.voxel_size)
    marker.scale = Vector3(x=size, y=size, z=size)
    marker.color = _CLOUD_COLOR
    marker.points = [Point(x=x, y=y, z=z) for x, y, z in layer.cell_centres.tolist()]
    return marker


def held_object_markers(model: RobotModel, q: np.ndarray, frame_id: str,
                        stamp: Optional[TimeMsg] = None, ns: str = 'attached_objects'
                        ) -> MarkerArray:
    """Return the model's attached objects, posed at ``q``, in the planning frame."""
    objects = getattr(model, 'attached_objects', ())
    T_links = model.link_pose_array(q) if objects else None
    markers = []
    for i, item in enumerate(objects):
        T = T_links[model.link_index(item.link)] @ item.shape.T_world_obstacle
        marker = obstacle_to_marker(dataclasses.replace(item.shape, T_world_obstacle=T), i,
                                    frame_id, ns, stamp)
        marker.color = _HELD_COLOR
        markers.append(marker)
    return MarkerArray(markers=markers)
