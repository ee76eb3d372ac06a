# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The obstacles received as markers: entries by (ns, id), lifetimes, frames and repeats.

- ``ADD`` (= ``MODIFY``) replaces the entry ``(ns, id)``; ``DELETE`` removes it;
  ``DELETEALL`` removes every entry of ``ns``, or every entry when ``ns`` is empty.
- ``lifetime`` of zero means forever; otherwise the entry expires that long after it arrived.
- ``header.frame_id`` must be the planning frame (the URDF root link) or a robot link; a link
  frame is placed by forward kinematics at the joint state current when the marker arrived
  (or, for markers that arrive before the robot, when the next plan starts).
"""

import math
from typing import Callable, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple

import numpy as np
from visualization_msgs.msg import Marker

from ..exceptions import InputError
from ..collision.shapes import Obstacle
from .conversions import duration_to_seconds
from .marker_obstacles import (marker_content, marker_name, marker_to_obstacles,
                               OBSTACLE_MARKER_TYPES, place_obstacle)
from .mesh_policy import MeshLimits


class MarkerError(NamedTuple):
    """Why a marker was refused: a short cause (for rate-limited logs) and the words."""

    cause: str
    message: str


class _Entry(NamedTuple):
    frame_id: str
    local: Tuple[Obstacle, ...]  # in the marker frame
    expires: float  # [s] on the store's clock; inf: never
    placed: Optional[Tuple[Obstacle, ...]]  # in the planning frame, once the frame is known
    source: tuple = ()  # the marker's shape fields (marker_content), to spot a repeat


# Resolves a frame id to T_world_frame (4, 4); None while it cannot yet be known (no robot
# or no joint state); raises InputError for a frame that is not the robot's.
FrameResolver = Callable[[str], Optional[np.ndarray]]


class ObstacleStore:
    """The obstacles received as markers, keyed by (ns, id), with lifetimes and frames.

    Not thread-safe: the node calls it under its own lock.
    """

    def __init__(self, package_paths: Sequence[str] = (), cache_dir: Optional[str] = None,
                 limits: MeshLimits = MeshLimits()):
        """Start empty; ``package_paths`` resolve ``package://`` mesh resources."""
        self.package_paths = tuple(package_paths)
        self.cache_dir = cache_dir
        self.limits = limits
        self._entries: Dict[Tuple[str, int], _Entry] = {}
        self._owners: Dict[str, Tuple[str, int]] = {}  # obstacle name -> its entry's key
        self._root: Optional[str] = None  # the planning frame, as the last resolver told

    def __len__(self) -> int:
        """Return the number of marker entries (a list marker is one entry)."""
        return len(self._entries)

    def apply(self, marker: Marker, now: float, resolve: FrameResolver) -> Optional[MarkerError]:
        """Apply one marker's action at time ``now`` [s]; returns why it was refused, if so.

        A refused ADD leaves the previous entry of its (ns, id) untouched.
        """
        key = (marker.ns, int(marker.id))
        action = marker.action
        self._root = self._root_of(resolve)
        if action == Marker.DELETE:
            self._remove(key)
            return None
        if action == Marker.DELETEALL:
            if marker.ns:
                for k in [k for k in self._entries if k[0] == marker.ns]:
                    self._remove(k)
            else:
                self._entries.clear()
                self._owners.clear()
            return None
        if action != Marker.ADD:
            return MarkerError('action', f'marker {marker_name(marker)!r}: unknown action '
                                         f'{action} (use ADD/MODIFY 0, DELETE 2, DELETEALL 3)')
        frame = marker.header.frame_id.lstrip('/')
        if not frame:
            return MarkerError('frame', f'marker {marker_name(marker)!r} has no '
                                        f'header.frame_id; use the planning frame or a link')
        lifetime = duration_to_seconds(marker.lifetime)
        expires = now + lifetime if lifetime > 0 else math.inf
        source = marker_content(marker)
        previous = self._entries.get(key)
        if previous is not None and previous.source == source and previous.placed is not None \
                and frame == self._root_of(resolve):
            # A repeat in the planning frame: same obstacles, only the lifetime restarts.
            self._entries[key] = previous._replace(expires=expires)
            return None
        try:
            local = tuple(marker_to_obstacles(marker, self.package_paths, self.cache_dir,
                                              self.limits))
        except InputError as error:
            cause = 'type' if marker.type not in OBSTACLE_MARKER_TYPES else 'shape'
            return MarkerError(cause, str(error))
        clash = [o.name for o in local if self._owners.get(o.name, key) != key]
        if clash:
            other = self._owners[clash[0]]
            return MarkerError('name', f'marker {marker_name(marker)!r}: obstacle name '
                                       f'{clash[0]!r} is already taken by marker '
                                       f'{other[0]}/{other[1]}; use another ns or id')
        entry = _Entry(frame, local, expires, None, source)
        try:
            entry = self._place(entry, resolve)
        except InputError as error:
            return MarkerError('frame', f'marker {marker_name(marker)!r}: {error}')
        self._remove(key)
        self._entries[key] = entry
        self._owners.update((o.name, key) for o in local)
        return None

    def repeatable(self, markers: Sequence[Marker]) -> Optional[Tuple]:
        """Keys and lifetimes to refresh when these markers come again unchanged, or None.

        None when applying them again could differ from refreshing: an action other than
        ADD, a refused marker, or a marker not placed in the planning frame.
        """
        out = []
        for marker in markers:
            key = (marker.ns, int(marker.id))
            entry = self._entries.get(key)
            if marker.action != Marker.ADD or entry is None or entry.placed is None or \
                    entry.source != marker_content(marker) or entry.frame_id != self._root:
                return None
            out.append((key, duration_to_seconds(marker.lifetime)))
        return tuple(out)

    def refresh(self, keys: Sequence[Tuple[Tuple[str, int], float]], now: float) -> bool:
        """Restart the lifetimes of entries of a repeated message.

        Returns False (and changes nothing) when one of them is gone: apply it again then.
        """
        self.prune(now)
        if not all(key in self._entries for key, _ in keys):
            return False
        for key, lifetime in keys:
            self._entries[key] = self._entries[key]._replace(
                expires=now + lifetime if lifetime > 0 else math.inf)
        return True

    @staticmethod
    def _root_of(resolve: FrameResolver) -> Optional[str]:
        return getattr(resolve, 'root_link', None)

    def _remove(self, key: Tuple[str, int]) -> None:
        entry = self._entries.pop(key, None)
        if entry is not None:
            for obstacle in entry.local:
                self._owners.pop(obstacle.name, None)

    @staticmethod
    def _place(entry: _Entry, resolve: FrameResolver) -> _Entry:
        T = resolve(entry.frame_id)
        if T is None:
            return entry
        return entry._replace(placed=tuple(place_obstacle(o, T) for o in entry.local))

    def prune(self, now: float) -> None:
        """Drop entries whose lifetime has passed."""
        for key in [k for k, e in self._entries.items() if e.expires <= now]:
            self._remove(key)

    def snapshot(self, now: float, resolve: FrameResolver
                 ) -> Tuple[List[Obstacle], List[MarkerError]]:
        """Live obstacles in the planning frame, and the entries dropped for their frames.

        Entries that arrived before their frame could be placed are placed now; those whose
        frame still cannot be placed are left out (and kept for later).
        """
        self.prune(now)
        obstacles, errors = [], []
        for key, entry in list(self._entries.items()):
            if entry.placed is None:
                try:
                    entry = self._place(entry, resolve)
                except InputError as error:
                    self._remove(key)
                    errors.append(MarkerError('frame', f'marker {key[0]}/{key[1]}: {error}'))
                    continue
                self._entries[key] = entry
            if entry.placed is not None:
                obstacles.extend(entry.placed)
        return obstacles, errors


def frame_resolver(model, root_link: str, positions: Optional[Mapping[str, float]]
                   ) -> FrameResolver:
    """Return a FrameResolver for a robot model at named joint positions.

    Args:
        model: a RobotModel, or None before the robot is known.
        root_link: the planning frame.
        positions: the current joint state (None before one arrived).
    """
    transforms: Dict[str, np.ndarray] = {}

    def resolve(frame: str) -> Optional[np.ndarray]:
        if model is None:
            return None
        if frame == root_link:
            return np.eye(4)
        if frame not in model.link_names:
            raise InputError(f'frame {frame!r} is neither the planning frame {root_link!r} '
                             f'nor a link of robot {model.name!r}')
        if positions is None:
            return None
        if not transforms:
            missing = [n for n in model.joint_names if n not in positions]
            if missing:
                return None
            q = np.array([positions[n] for n in model.joint_names])
            transforms.update(model.link_transforms(q))
        return transforms[frame]

    resolve.root_link = root_link
    return resolve
