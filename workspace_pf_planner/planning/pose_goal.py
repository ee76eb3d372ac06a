# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A pose goal for the tool: its points, targets, errors and the arm's reach (docs/METHOD.md).

The tool's pose is pinned by three attractive points: its origin and two points ``LEVER``
along its x and y axes. Their targets are where the goal pose puts them; the other
attractive points have none. A rotation by θ moves the axis points by about LEVER·θ, so with
LEVER = 0.1 m an orientation tolerance of 0.01 rad is a displacement of 1 mm, the scale of
the default position tolerance: one gain ζ then weighs both alike.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple, Optional, Tuple

import numpy as np

from ..exceptions import InputError
from ..model.robot_model import RobotModel
from .control_points import ControlPoints

# Distance of the orientation points from the tool's origin [m].
LEVER = 0.1
DEFAULT_POSITION_TOLERANCE = 1e-3  # [m]
DEFAULT_ORIENTATION_TOLERANCE = 0.01  # [rad]
# Share of the tolerances the descent aims within.
AIM = 0.5


def quaternion_matrix(xyzw) -> np.ndarray:
    """Return the rotation matrix (3, 3) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in xyzw)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_quaternion(R: np.ndarray) -> np.ndarray:
    """Return the unit quaternion (x, y, z, w), w >= 0, of a rotation matrix (3, 3)."""
    w = 0.5 * math.sqrt(max(1.0 + R[0, 0] + R[1, 1] + R[2, 2], 0.0))
    x = 0.5 * math.sqrt(max(1.0 + R[0, 0] - R[1, 1] - R[2, 2], 0.0))
    y = 0.5 * math.sqrt(max(1.0 - R[0, 0] + R[1, 1] - R[2, 2], 0.0))
    z = 0.5 * math.sqrt(max(1.0 - R[0, 0] - R[1, 1] + R[2, 2], 0.0))
    x = math.copysign(x, R[2, 1] - R[1, 2])
    y = math.copysign(y, R[0, 2] - R[2, 0])
    z = math.copysign(z, R[1, 0] - R[0, 1])
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Return the angle [rad] of the relative rotation R_aᵀ R_b."""
    E = R_a.T @ R_b
    cosine = 0.5 * (np.trace(E) - 1.0)
    sine = 0.5 * float(np.linalg.norm([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0],
                                       E[1, 0] - E[0, 1]]))
    return math.atan2(sine, cosine)


@dataclass(frozen=True)
class PoseGoal:
    """The pose of a tool link, in the URDF root frame, and the tolerances that reach it.

    An orientation tolerance of π or more asks for the position only.
    """

    position: Tuple[float, float, float]  # [m]
    orientation: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w
    link: Optional[str] = None  # None: the planner's tool (the last attractive point's link)
    position_tolerance: float = DEFAULT_POSITION_TOLERANCE  # [m]
    orientation_tolerance: float = DEFAULT_ORIENTATION_TOLERANCE  # [rad]

    def __post_init__(self):
        """Check shapes, finiteness, a unit quaternion and positive tolerances."""
        position = np.asarray(self.position, dtype=float)
        orientation = np.asarray(self.orientation, dtype=float)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise InputError(f'a pose goal position needs 3 finite numbers [m], got '
                             f'{list(np.ravel(position))}')
        if orientation.shape != (4,) or not np.all(np.isfinite(orientation)):
            raise InputError(f'a pose goal orientation needs a quaternion of 4 finite '
                             f'numbers (x, y, z, w), got {list(np.ravel(orientation))}')
        norm = float(np.linalg.norm(orientation))
        if abs(norm - 1.0) > 1e-3:
            raise InputError(f'a pose goal orientation must be a unit quaternion '
                             f'(x, y, z, w); its norm is {norm:.6f}')
        if not self.position_tolerance > 0 or not math.isfinite(self.position_tolerance):
            raise InputError(f'position_tolerance must be positive [m], got '
                             f'{self.position_tolerance}')
        if not self.orientation_tolerance > 0:
            raise InputError(f'orientation_tolerance must be positive [rad], got '
                             f'{self.orientation_tolerance}')
        object.__setattr__(self, 'position', tuple(float(v) for v in position))
        object.__setattr__(self, 'orientation', tuple(float(v) for v in orientation / norm))

    @property
    def position_only(self) -> bool:
        """Return True when any orientation reaches the goal."""
        return self.orientation_tolerance >= math.pi

    @property
    def rotation(self) -> np.ndarray:
        """Return R_world_goal (3, 3)."""
        return quaternion_matrix(self.orientation)

    def errors(self, T_world_link: np.ndarray) -> Tuple[float, float]:
        """Return the position error [m] and rotation angle [rad] of a link pose (4, 4)."""
        position = float(np.linalg.norm(T_world_link[:3, 3] - np.asarray(self.position)))
        return position, rotation_angle(self.rotation, T_world_link[:3, :3])

    def reached_by(self, T_world_link: np.ndarray) -> bool:
        """Return True when a link pose is within both tolerances."""
        position, angle = self.errors(T_world_link)
        return position <= self.position_tolerance and (
            self.position_only or angle <= self.orientation_tolerance)


def pose_control_points(model: RobotModel, link: str, gain: float, position_only: bool
                        ) -> ControlPoints:
    """Return the tool's attractive points: its origin and, for an orientation, x and y.

    Each gets the gain ζ; see the module's docstring for LEVER.
    """
    local = np.array([[0.0, 0.0, 0.0]] if position_only else
                     [[0.0, 0.0, 0.0], [LEVER, 0.0, 0.0], [0.0, LEVER, 0.0]])
    index = model.link_index(link)
    return ControlPoints(np.full(len(local), index, dtype=int), local,
                         np.full(len(local), float(gain)))


def pose_targets(points: ControlPoints, goal: PoseGoal) -> np.ndarray:
    """Return where the goal pose puts the points (P, 3) [m], in the world frame."""
    return points.points @ goal.rotation.T + np.asarray(goal.position)


def reach_bound(model: RobotModel, link: str, q: np.ndarray) -> Tuple[np.ndarray, float]:
    """Return the centre (3,) [m] and radius [m] of a ball holding every pose of ``link``.

    The centre is the origin of the first planned joint that moves the link (no planned
    joint moves it); the radius bounds the chain's length from there (``chain_offsets``).
    """
    distance, moves = model.chain_offsets()
    index = model.link_index(link)
    movers = [k for k in range(model.dof) if moves[k, index]]
    if not movers:
        raise InputError(f'no planned joint moves the pose goal link {link!r}')
    first = max(movers, key=lambda k: distance[k, index])
    child = model.link_index(model.child_link(model.joint_names[first]))
    centre = model.link_pose_array(q)[child, :3, 3]
    return centre, float(distance[first, index])


class PoseTest(NamedTuple):
    """A pose goal as the compiled descent tests it (``kernels.Settings``' pose fields)."""

    pose_link: int
    pose_rotation: np.ndarray  # (3, 3)
    pose_position: np.ndarray  # (3,) [m]
    position_tolerance: float  # [m]
    orientation_tolerance: float  # [rad]
    pose_lever: float  # [m]


def pose_test(model: RobotModel, goal: PoseGoal, link: str) -> PoseTest:
    """Return the compiled descent's test of ``goal`` on ``link``.

    Position only, the angle is not weighed and passes at any value. The descent aims at
    AIM times the tolerances, so that the pose another forward kinematics computes (or the
    timed trajectory's end) is within them with a margin.
    """
    return PoseTest(model.link_index(link), np.ascontiguousarray(goal.rotation),
                    np.ascontiguousarray(goal.position, dtype=float),
                    AIM * float(goal.position_tolerance),
                    np.inf if goal.position_only else AIM * float(goal.orientation_tolerance),
                    0.0 if goal.position_only else LEVER)
