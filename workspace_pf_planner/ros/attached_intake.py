# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Held objects as markers: each ``attached_objects`` marker hangs a shape on a robot link.

- ``header.frame_id`` names the link that holds the object; the marker's pose and shape are
  in that link's frame (any obstacle marker type).
- ``ADD`` replaces the entry ``(ns, id)``; ``DELETE`` detaches it; ``DELETEALL`` detaches every
  entry of ``ns``, or all of them when ``ns`` is empty.
- The object collides with the world and the rest of the robot, not with its link nor its
  touch links (``attach_touch_links``; empty: every link below the holding link, a gripper's
  fingers).
"""

from typing import Dict, Optional, Sequence, Tuple

from visualization_msgs.msg import Marker

from ..collision.attached import AttachedObject, links_below
from ..exceptions import InputError
from ..model.robot_model import RobotModel
from .marker_obstacles import marker_name, marker_to_obstacles
from .mesh_policy import MeshLimits
from .obstacle_store import MarkerError


class HeldObjects:
    """The objects the robot holds, keyed by (ns, id). Not thread-safe: used under a lock."""

    def __init__(self):
        """Hold nothing."""
        self._entries: Dict[Tuple[str, int], Tuple[AttachedObject, ...]] = {}
        self._objects: Tuple[AttachedObject, ...] = ()

    def __len__(self) -> int:
        """Return the number of held objects (a list marker gives one per point)."""
        return len(self._objects)

    def objects(self) -> Tuple[AttachedObject, ...]:
        """Return the held objects: the same tuple until an entry changes."""
        return self._objects

    def apply(self, marker: Marker, model: Optional[RobotModel],
              touch_links: Sequence[str] = (), package_paths: Sequence[str] = (),
              limits: MeshLimits = MeshLimits()) -> Optional[MarkerError]:
        """Apply one marker's action; return why it was refused, if it was.

        Args:
            marker: a marker whose frame is the holding link.
            model: the robot (None before one: the marker is refused, the robot's links
                unknown).
            touch_links: links the object may touch; empty: every link below its own.
            package_paths: directories for ``package://`` meshes.
            limits: bounds of mesh resources.
        """
        key = (marker.ns, int(marker.id))
        if marker.action == Marker.DELETE:
            self._entries.pop(key, None)
        elif marker.action == Marker.DELETEALL:
            self._entries = {k: v for k, v in self._entries.items()
                             if marker.ns and k[0] != marker.ns}
        elif marker.action != Marker.ADD:
            return MarkerError('action', f'attached object {marker_name(marker)!r}: unknown '
                                         f'action {marker.action} (ADD 0, DELETE 2, '
                                         'DELETEALL 3)')
        else:
            error = self._add(key, marker, model, touch_links, package_paths, limits)
            if error is not None:
                return error
        self._objects = tuple(o for entry in self._entries.values() for o in entry)
        return None

    def _add(self, key, marker: Marker, model: Optional[RobotModel], touch_links,
             package_paths, limits) -> Optional[MarkerError]:
        name = marker_name(marker)
        link = marker.header.frame_id.lstrip('/')
        if model is None:
            return MarkerError('model', f'attached object {name!r}: no robot model yet to '
                                        'hang it on; send it again once the robot is known')
        if link not in model.link_names:
            return MarkerError('frame', f'attached object {name!r}: frame {link!r} is not a '
                                        f'link of robot {model.name!r}; header.frame_id must '
                                        'be the link that holds it')
        unknown = [t for t in touch_links if t not in model.link_names]
        if unknown:
            return MarkerError('touch_links', f'attached object {name!r}: attach_touch_links '
                                              f'{unknown} are not links of robot '
                                              f'{model.name!r}')
        try:
            shapes = marker_to_obstacles(marker, package_paths, None, limits)
        except InputError as error:
            return MarkerError('shape', str(error))
        touching = tuple(touch_links) if touch_links else links_below(model, link)
        self._entries[key] = tuple(AttachedObject(s, link, touching) for s in shapes)
        return None

    def valid_for(self, model: RobotModel) -> Tuple[AttachedObject, ...]:
        """Return the held objects whose links ``model`` has (another robot drops the rest)."""
        objects = self._objects
        if all(o.link in model.link_names and all(t in model.link_names for t in o.touch_links)
               for o in objects):
            return objects
        return tuple(o for o in objects if o.link in model.link_names
                     and all(t in model.link_names for t in o.touch_links))
