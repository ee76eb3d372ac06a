# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""What the node perceives, as plain data: the newest cloud layer and the frames it may use.

rclpy-free. ``PerceptionSettings`` are the node's perception parameters; ``CloudInputs`` turns
one PointCloud2 into a layer for the robot of the moment (its intake, frames and self filter
built once per robot and settings) and holds the newest layer. The node calls ``layer_of``
outside its lock (it is the costly part) and ``put`` under it.
"""

from typing import Callable, NamedTuple, Optional, Tuple

import numpy as np

from ..collision.robot_geometry import RobotGeometry
from ..collision.shapes import Obstacle
from ..exceptions import InputError
from ..model.robot_model import RobotModel
from .cloud_buffer import CloudBuffer
from .cloud_layer import CloudIntake, CloudLayer
from .frames import FrameTree


class PerceptionSettings(NamedTuple):
    """The node's parameters of clouds, frames and held objects."""

    voxel_size: float = 0.02  # [m]
    self_filter_padding: float = 0.02  # [m]
    persistence: float = 0.0  # [s]; <= 0: a cloud is kept until the next one
    max_points: int = 2_000_000  # clouds announcing more points are refused
    marker_interval: float = 1.0  # [s] between cloud markers; 0: none
    world_frame: str = ''
    world_to_planning_frame: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    static_frames: Tuple[str, ...] = ()
    attach_touch_links: Tuple[str, ...] = ()  # empty: every link below the holding link
    align_grid: bool = True  # the voxel grid lined up with the first cloud's walls
    grid_yaw: float = 0.0  # [rad] the voxel grid's turn about z when not aligned

    def frames(self, planning_frame: str) -> FrameTree:
        """Return the frame tree these settings give over ``planning_frame``.

        Raises:
            InputError: malformed frames, a cycle, a static frame named as the planning or
                world frame.
        """
        return FrameTree.from_parameters(planning_frame, self.world_frame,
                                         self.world_to_planning_frame, self.static_frames)


def check_frames(world_frame: str, world_to_planning_frame, static_frames) -> Optional[str]:
    """Return why frame parameters cannot form a frame tree, or None when they can.

    The planning frame is not known before the robot: a name no frame can have stands in.
    """
    try:
        FrameTree.from_parameters('\0planning frame', world_frame,
                                  tuple(world_to_planning_frame), tuple(static_frames))
    except InputError as error:
        return str(error)
    return None


class CloudTake(NamedTuple):
    """One cloud taken into a layer, and what it cost."""

    layer: CloudLayer
    seconds: float  # [s] from the message's bytes to the merged boxes


class CloudInputs:
    """The newest cloud layer of the current robot, with the intake that builds it.

    ``layer_of`` is called by one thread (the node's executor); ``put``, ``obstacles`` and
    ``layer`` under the node's lock.
    """

    def __init__(self, settings: PerceptionSettings = PerceptionSettings()):
        """Hold no robot and no layer yet."""
        self.settings = settings
        self._intake_key = None
        self._model: Optional[RobotModel] = None
        self._intake: Optional[CloudIntake] = None
        self._buffer: Optional[CloudBuffer] = None

    def configure(self, settings: PerceptionSettings) -> None:
        """Take new settings; the next cloud builds the intake again if they changed it."""
        self.settings = settings
        if self._buffer is not None:
            self._buffer.persistence = settings.persistence
            self._buffer.max_points = settings.max_points

    def layer_of(self, cloud, model: RobotModel, T_links: Optional[np.ndarray],
                 clock: Callable[[], float]) -> CloudTake:
        """Return the layer of one PointCloud2 for ``model`` at link poses ``T_links``.

        Args:
            cloud: a ``sensor_msgs/PointCloud2``.
            model: the robot (its root link is the planning frame).
            T_links: (L, 4, 4) link poses at the newest joint state; None: no self filter,
                and clouds in link frames are refused.
            clock: a monotonic clock [s], to time the take.

        Raises:
            InputError: a cloud in an unknown frame, malformed or too large, or settings
                that do not form a frame tree.
        """
        buffer = self._buffer_for(model)
        began = clock()
        frame = cloud.header.frame_id

        def link_pose(name):
            if name not in model.link_names or T_links is None:
                return None
            return T_links[model.link_index(name)]
        T_planning_cloud = buffer.frames.T_planning_frame(frame, link_pose)
        if T_planning_cloud is None:
            anchor, _ = buffer.frames.anchor(frame)
            if anchor in model.link_names:
                raise InputError(f'point cloud in frame {frame!r} of robot link {anchor!r}, '
                                 'and no joint state yet to place it')
            raise InputError(f'point cloud in unknown frame {frame!r} (known: the planning '
                             f'frame {model.root_link!r}, world_frame, static_frames and '
                             'robot links)')
        layer = buffer.layer_from(cloud, T_planning_cloud, T_links)
        return CloudTake(layer, clock() - began)

    def put(self, layer: CloudLayer, now: float) -> None:
        """Make ``layer`` the newest (call under the node's lock)."""
        if self._buffer is not None and self._buffer.intake is self._intake:
            self._buffer.put(layer, now)

    def layer(self, now: float) -> Optional[CloudLayer]:
        """Return the newest layer, None when there is none or it expired."""
        return None if self._buffer is None else self._buffer.layer(now)

    def obstacles(self, now: float) -> Tuple[Obstacle, ...]:
        """Return the newest layer's boxes, built once per layer."""
        return () if self._buffer is None else self._buffer.obstacles(now)

    def forget(self) -> None:
        """Drop the layer and the intake (a new robot: its clouds must be taken again)."""
        self._intake_key, self._intake, self._buffer, self._model = None, None, None, None

    def _buffer_for(self, model: RobotModel) -> CloudBuffer:
        settings = self.settings
        key = (settings.voxel_size, settings.self_filter_padding,
               settings.world_frame, tuple(settings.world_to_planning_frame),
               tuple(settings.static_frames), settings.align_grid, settings.grid_yaw)
        if key != self._intake_key or self._buffer is None or model is not self._model:
            frames = settings.frames(model.root_link)
            # Its own geometry: RobotGeometry is not thread-safe, and the self filter needs
            # every link, not only the planned joints'.
            robot = RobotGeometry(model, (), self_collision=False)
            intake = CloudIntake(robot, settings.voxel_size, settings.self_filter_padding,
                                 grid_yaw=None if settings.align_grid else settings.grid_yaw)
            self._intake, self._intake_key = intake, key
            self._buffer = CloudBuffer(intake, frames, settings.persistence,
                                       settings.max_points)
            self._model = model
        return self._buffer
