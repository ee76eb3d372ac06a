# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Frames without tf2: a world frame and static sensor frames, as plain data.

tf2 is not on PyPI, so the frames a cell uses (``world``, ``map``, ``camera_link``) are given
as a static transform publisher would give them: a parent, a child and the child's pose in
the parent, ``x y z qx qy qz qw``. ``FrameTree.T_planning_frame`` chains them down to the
planning frame (the robot's root link). Robot links are resolved by the caller, who has the
robot's state.
"""

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from ..exceptions import InputError
from ..model.transforms import pose_matrix


def pose_from_values(values: Sequence[float], where: str) -> np.ndarray:
    """Return the transform (4, 4) of seven numbers ``x y z qx qy qz qw``.

    Raises:
        InputError: not seven finite numbers, or a zero quaternion.
    """
    values = list(values)
    if len(values) != 7 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                   and math.isfinite(v) for v in values):
        raise InputError(f'{where} must be seven finite numbers x y z qx qy qz qw, got '
                         f'{values}')
    return pose_matrix(values[:3], values[3:])


def invert(T: np.ndarray) -> np.ndarray:
    """Return the inverse of a rigid transform (4, 4)."""
    inverse = np.eye(4)
    inverse[:3, :3] = T[:3, :3].T
    inverse[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return inverse


@dataclass(frozen=True)
class FrameTree:
    """The planning frame, an optional world frame above it, and static frames below either.

    Attributes:
        planning_frame: the robot's root link; obstacles are planned in it.
        world_frame: a frame whose pose the planning frame has in it ('' for none).
        T_world_planning: (4, 4) the planning frame's pose in the world frame.
        static: child frame -> (parent frame, T_parent_child).
    """

    planning_frame: str
    world_frame: str = ''
    T_world_planning: np.ndarray = field(default_factory=lambda: np.eye(4))
    static: Dict[str, Tuple[str, np.ndarray]] = field(default_factory=dict)

    def __post_init__(self):
        """Reject frames that name themselves twice or form a cycle."""
        if not self.planning_frame:
            raise InputError('the planning frame needs a name')
        for child, (parent, _) in self.static.items():
            if child in (self.planning_frame, self.world_frame):
                raise InputError(f'static frame {child!r} is the planning or world frame')
            if not parent:
                raise InputError(f'static frame {child!r} needs a parent frame')
        for child in self.static:
            self._chain(child)

    @classmethod
    def from_parameters(cls, planning_frame: str, world_frame: str = '',
                        world_to_planning_frame: Sequence[float] = (0, 0, 0, 0, 0, 0, 1),
                        static_frames: Sequence[str] = ()) -> 'FrameTree':
        """Return the tree the node's parameters describe.

        Args:
            planning_frame: the robot's root link.
            world_frame: the world frame's name ('' for none).
            world_to_planning_frame: the planning frame's pose in the world frame,
                ``x y z qx qy qz qw`` (``static_transform_publisher``'s order, world first).
            static_frames: entries ``'child parent x y z qx qy qz qw'``, the child's pose in
                the parent (the world, the planning frame or another static frame).

        Raises:
            InputError: a malformed entry, a frame given twice, a cycle.
        """
        static = {}
        for entry in static_frames:
            words = str(entry).split()
            if len(words) != 9:
                raise InputError(f'static frame {entry!r} must be "child parent x y z qx qy qz '
                                 f'qw"')
            try:
                values = [float(w) for w in words[2:]]
            except ValueError as error:
                raise InputError(f'static frame {entry!r}: {error}') from error
            if words[0] in static:
                raise InputError(f'static frame {words[0]!r} is given twice')
            static[words[0]] = (words[1], pose_from_values(values, f'static frame {words[0]!r}'))
        T_world_planning = pose_from_values(world_to_planning_frame, 'world_to_planning_frame')
        return cls(planning_frame, world_frame, T_world_planning, static)

    def knows(self, frame: str) -> bool:
        """Return whether ``frame`` is the planning, world or a static frame."""
        return frame in (self.planning_frame, self.world_frame) or frame in self.static

    def T_planning_frame(self, frame: str, link_pose: Optional[Callable[[str], Optional[
            np.ndarray]]] = None) -> Optional[np.ndarray]:
        """Return the transform (4, 4) of poses in ``frame`` to the planning frame.

        Args:
            frame: the frame of a message ('' is the planning frame).
            link_pose: a robot link's T_planning_link, or None for a name that is not a
                link; static frames may hang on a link (a wrist camera).

        Returns:
            The transform, or None when ``frame`` (or the end of its static chain) is not
            known.
        """
        anchor, T_anchor_frame = self.anchor(frame)
        if anchor == self.planning_frame or anchor == '':
            return T_anchor_frame
        if self.world_frame and anchor == self.world_frame:
            return invert(self.T_world_planning) @ T_anchor_frame
        T_planning_anchor = link_pose(anchor) if link_pose is not None else None
        return None if T_planning_anchor is None else T_planning_anchor @ T_anchor_frame

    def anchor(self, frame: str) -> Tuple[str, np.ndarray]:
        """Return the first frame above ``frame`` that is not static, and T_anchor_frame."""
        T = np.eye(4)
        for parent, T_parent_child in self._chain(frame):
            T = T_parent_child @ T
            frame = parent
        return frame, T

    def _chain(self, frame: str):
        """Return the (parent, T_parent_child) steps from ``frame`` up to the first non-static."""
        steps, seen = [], {frame}
        while frame in self.static:
            parent, T = self.static[frame]
            steps.append((parent, T))
            if parent in seen:
                raise InputError(f'static frames form a cycle through {parent!r}')
            seen.add(parent)
            frame = parent
        return steps
