# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Robot kinematics for a chosen set of planned joints: forward kinematics, Jacobians, limits.

Names are frame-explicit: ``T_world_link`` maps link coordinates to the root link's frame
(called *world* here: the planning frame), ``p_world_point`` is a point in that frame.
"""

import os
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import kernels
from ..exceptions import UnknownJointError, UrdfError
from .joint_selection import planned_joint_names, variable_map
from .urdf_parser import load_urdf, parse_kinematic_tree


class RobotModel:
    """Kinematics and limits of a URDF robot, for a chosen set of planned joints.

    The configuration ``q`` used by every method holds the planned joints only, in
    ``joint_names`` order; the other movable joints are held at ``held_positions`` and mimic
    joints follow their masters. Variables v (every movable joint) are ``A q + b``.
    """

    def __init__(self, robot: 'yourdfpy.Robot', package_paths: Sequence[str] = (),  # noqa: F821
                 base_dir: Optional[str] = None,
                 planned_joints: Optional[Sequence[str]] = None,
                 held_positions: Optional[Mapping[str, float]] = None):
        """Build the arrays from a parsed yourdfpy robot; prefer the ``from_urdf_*`` helpers.

        Raises:
            UrdfError: the description has no links, several roots, a loop or bad joints.
            UnknownJointError: a planned or held joint the robot does not have.
            ResourceError: a collision mesh that cannot be resolved.
        """
        self.name = robot.name
        self._robot = robot
        self.package_paths = tuple(str(p) for p in package_paths)
        self.base_dir = base_dir
        self.tree = parse_kinematic_tree(robot, self.package_paths, base_dir)
        tree = self.tree
        self.root_link = tree.root_link
        self.link_names = tree.link_names
        self.variable_names = tree.variable_names
        self.mimic = tree.mimic
        self.collision_elements = tree.collision_elements
        planned = planned_joint_names(tree, planned_joints, held_positions or {})
        self.joint_names = tuple(planned)
        self._A, self._b, self.held_positions = variable_map(tree, planned, held_positions or {})
        idx = np.array([tree.variable_indices[n] for n in planned], dtype=int)
        self.lower_limits = tree.variable_lower[idx].copy()
        self.upper_limits = tree.variable_upper[idx].copy()
        self.velocity_limits = tree.variable_velocity[idx].copy()
        for array in (self.lower_limits, self.upper_limits, self.velocity_limits, self._A,
                      self._b):
            array.setflags(write=False)
        self._cache_key: Optional[bytes] = None
        self._cache: Tuple[np.ndarray, np.ndarray, np.ndarray] = ()

    # --- construction -------------------------------------------------------------------

    @classmethod
    def from_urdf_file(cls, path: str, package_paths: Sequence[str] = (),
                       planned_joints: Optional[Sequence[str]] = None,
                       held_positions: Optional[Mapping[str, float]] = None) -> 'RobotModel':
        """Load a URDF file; relative mesh paths are relative to its directory."""
        if not os.path.isfile(path):
            raise UrdfError(f'URDF file {path!r} does not exist')
        with open(path, 'r', encoding='utf-8') as stream:
            text = stream.read()
        return cls.from_urdf_string(text, package_paths, base_dir=os.path.dirname(
            os.path.abspath(path)), planned_joints=planned_joints, held_positions=held_positions)

    @classmethod
    def from_urdf_string(cls, text: str, package_paths: Sequence[str] = (),
                         base_dir: Optional[str] = None,
                         planned_joints: Optional[Sequence[str]] = None,
                         held_positions: Optional[Mapping[str, float]] = None) -> 'RobotModel':
        """Parse URDF XML text.

        Raises:
            UrdfError: malformed XML or a description without links.
        """
        return cls(load_urdf(text), package_paths, base_dir, planned_joints, held_positions)

    def with_joints(self, planned_joints: Optional[Sequence[str]] = None,
                    held_positions: Optional[Mapping[str, float]] = None) -> 'RobotModel':
        """Return a model of the same robot with other planned joints or held positions."""
        return RobotModel(self._robot, self.package_paths, self.base_dir, planned_joints,
                          held_positions)

    # --- queries ------------------------------------------------------------------------

    @property
    def dof(self) -> int:
        """Return the number of planned joints."""
        return len(self.joint_names)

    def link_index(self, link: str) -> int:
        """Return the index of ``link`` in ``link_names``; raise UrdfError for an unknown one."""
        return self.tree.link_index(link)

    def joint_index(self, joint: str) -> int:
        """Return the index of a planned joint in ``joint_names``."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise UnknownJointError(f'{joint!r} is not a planned joint (planned: '
                                    f'{list(self.joint_names)})') from None

    def configuration(self, positions: Mapping[str, float]) -> np.ndarray:
        """Return the planned-joint vector of named positions; every planned joint is needed.

        Raises:
            UnknownJointError: a name that is not a planned joint, or a missing one.
        """
        unknown = [name for name in positions if name not in self.joint_names]
        if unknown:
            raise UnknownJointError(f'unknown joints {unknown}: planned joints are '
                                    f'{list(self.joint_names)}')
        missing = [name for name in self.joint_names if name not in positions]
        if missing:
            raise UnknownJointError(f'no value for planned joints {missing}')
        return np.array([float(positions[name]) for name in self.joint_names])

    def variable_values(self, q: np.ndarray) -> Dict[str, float]:
        """Return every movable joint's value (planned, held and mimic) at ``q``."""
        v = self._A @ np.asarray(q, float) + self._b
        return dict(zip(self.variable_names, v.tolist()))

    def within_limits(self, q: np.ndarray, tolerance: float = 0.0) -> bool:
        """Return True when every planned joint lies inside its limits (inclusive)."""
        q = np.asarray(q, float)
        return bool(np.all(q >= self.lower_limits - tolerance)
                    and np.all(q <= self.upper_limits + tolerance))

    def _kinematics_at(self, Q: np.ndarray):
        """Return link poses (K, L, 4, 4), world joint axes and origins (K, V, 3) at Q (K, n)."""
        return kernels.forward_kinematics(np.ascontiguousarray(Q, dtype=float),
                                          self.kernel_kinematics)

    def joint_frames(self, q: np.ndarray):
        """Return T_world_link (L, 4, 4), world joint axes and origins (V, 3) at ``q``.

        Cached per q. With ``kernel_jacobians`` they make the point Jacobians
        (``points_jacobians``).
        """
        q = np.asarray(q, dtype=float)
        key = q.tobytes()
        if key == self._cache_key:
            return self._cache
        T, z, o = self._kinematics_at(q[None])
        self._cache_key = key
        self._cache = (T[0], z[0], o[0])
        return self._cache

    @property
    def kernel_kinematics(self):
        """Return the constants the compiled forward kinematics takes after Q: A, b, joints."""
        return kernels.Kinematics(self._A, self._b, *self.tree.kinematics)

    @property
    def kernel_jacobians(self):
        """Return the constants of point Jacobians: moves (L, V), revolute (V,), A (V, n).

        Which variables move each link, which are revolute, and the map from planned joints
        to variables: a point's Jacobian is its variable Jacobian @ A.
        """
        return kernels.Jacobians(self.tree.variable_moves_link, self.tree.variable_revolute,
                                 self._A)

    def link_pose_array(self, q: np.ndarray) -> np.ndarray:
        """Return ``T_world_link`` of every link, in ``link_names`` order: (L, 4, 4)."""
        return self.joint_frames(q)[0]

    def link_transforms(self, q: np.ndarray) -> Dict[str, np.ndarray]:
        """Return link name to ``T_world_link`` (4 x 4) at planned configuration ``q``."""
        T = self.joint_frames(q)[0]
        return {name: T[i].copy() for i, name in enumerate(self.link_names)}

    def link_pose_batch(self, Q: np.ndarray) -> np.ndarray:
        """Return ``T_world_link`` for many configurations at once: (K, n) -> (K, L, 4, 4).

        A densely interpolated motion costs little more than one configuration.
        """
        return self._kinematics_at(np.asarray(Q, dtype=float).reshape(-1, self.dof))[0]

    def points_jacobians(self, q: np.ndarray, link_indices: np.ndarray,
                         p_world_points: np.ndarray) -> np.ndarray:
        """Return the linear-velocity Jacobians of world points rigidly attached to links.

        Column k is ``z_k x (p - o_k)`` for a revolute joint and ``z_k`` for a prismatic one,
        zero for joints that do not move the point's link; mimic joints add to their master.

        Args:
            q: planned configuration (n,).
            link_indices: link of each point (P,).
            p_world_points: the points in the world frame (P, 3).

        Returns:
            (P, 3, n) Jacobians with respect to the planned joints.
        """
        _, z, o = self.joint_frames(q)
        return kernels.point_jacobians(
            z, o, self.kernel_jacobians,
            np.asarray(link_indices, dtype=np.int64).reshape(-1),
            np.ascontiguousarray(p_world_points, dtype=float).reshape(-1, 3))

    def axis_lever_arms(self, Q: np.ndarray, link_indices: np.ndarray,
                        p_world_centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """Return how fast each planned joint moves spheres attached to links: (K, P, n).

        At configurations Q (K, n) with sphere centres (K, P, 3). Entry (k, p, j) bounds the
        distance of sphere p from joint j's axis (revolute: distance from the centre to the
        axis line plus the radius; prismatic: 1, as the joint moves every point by its own
        change), 0 when the joint does not move the sphere's link; mimic joints add to their
        master. |q̇| @ row bounds the sphere's point speeds.
        """
        _, z, o = self._kinematics_at(np.asarray(Q, float))  # (K, V, 3)
        moves = self.tree.variable_moves_link[np.asarray(link_indices, dtype=int)]  # (P, V)
        r = p_world_centres[:, :, None, :] - o[:, None, :, :]  # (K, P, V, 3)
        z = z[:, None]
        along = r[..., 0] * z[..., 0] + r[..., 1] * z[..., 1] + r[..., 2] * z[..., 2]
        square = np.square(r[..., 0]) + np.square(r[..., 1]) + np.square(r[..., 2])
        off_axis = np.sqrt(np.maximum(square - np.square(along), 0.0)) + \
            np.asarray(radii, float)[:, None]
        levers = np.where(self.tree.variable_revolute, off_axis, 1.0) * moves
        return levers @ np.abs(self._A)

    def point_jacobian(self, q: np.ndarray, link: str, point: Sequence[float]) -> np.ndarray:
        """Return the linear-velocity Jacobian (3 x n) of ``point`` (in ``link``'s frame)."""
        index = self.link_index(link)
        T = self.joint_frames(q)[0][index]
        p_world = T[:3, :3] @ np.asarray(point, float) + T[:3, 3]
        return self.points_jacobians(q, np.array([index]), p_world[None])[0]

    def point_position(self, q: np.ndarray, link: str, point: Sequence[float]) -> np.ndarray:
        """Return the world position (3,) of ``point`` given in ``link``'s frame."""
        T = self.joint_frames(q)[0][self.link_index(link)]
        return T[:3, :3] @ np.asarray(point, float) + T[:3, 3]

    def link_moved_by_planned_joints(self, link: str) -> bool:
        """Return True when some planned joint moves ``link``."""
        moves = self.tree.variable_moves_link[self.link_index(link)]
        return bool(np.any(np.abs(moves.astype(float) @ self._A) > 0))

    def adjacent_link_pairs(self):
        """Return the pairs of links joined directly by a joint (names, parent first)."""
        return self.tree.adjacent_link_pairs()

    def root_distances(self) -> np.ndarray:
        """Return per link (L,) a bound of its origin's distance from the root's, any q."""
        return self.tree.root_distances()

    def chain_offsets(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return per link the length bound of the path from each planned joint's origin.

        Returns:
            distance (n, L): an upper bound of the distance from planned joint k's origin to
            link l's origin over all configurations (inf when k does not move l), and
            moves (n, L) booleans.
        """
        tree = self.tree
        distance = np.full((self.dof, len(self.link_names)), np.inf)
        moves = np.zeros((self.dof, len(self.link_names)), dtype=bool)
        for k in range(self.dof):
            for var in range(len(self.variable_names)):
                if self._A[var, k] == 0.0:
                    continue
                joint = list(tree.joint_variable).index(var)
                # Walk the subtree of this joint accumulating translation lengths.
                stack = [(tree.joint_child[joint], 0.0)]
                while stack:
                    link, length = stack.pop()
                    distance[k, link] = min(distance[k, link], length)
                    moves[k, link] = True
                    for j in np.nonzero(tree.joint_parent == link)[0]:
                        stack.append((tree.joint_child[j], length + tree.joint_offset_bound(j)))
        return distance, moves

    def drives_several_joints(self) -> np.ndarray:
        """Return per planned joint True when it moves several URDF joints (mimic joints)."""
        return np.count_nonzero(self._A, axis=0) > 1

    def moving_joints_between(self, link_a: str, link_b: str) -> int:
        """Return the number of joints planned joints move on the tree path between links."""
        path = self.tree.path_joints(self.link_index(link_a), self.link_index(link_b))
        variables = self.tree.joint_variable[path]
        return sum(1 for var in variables if var >= 0 and np.any(self._A[var] != 0.0))

    def sampling_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return planned-joint bounds for sampling: the limits, ±π for unlimited joints."""
        return (np.where(np.isfinite(self.lower_limits), self.lower_limits, -np.pi),
                np.where(np.isfinite(self.upper_limits), self.upper_limits, np.pi))

    def child_link(self, joint: str) -> str:
        """Return the child link of a joint of the URDF."""
        return self.link_names[self.tree.joint_child[self.tree.joint(joint)]]

    def fixed_descendants(self, link: str) -> list:
        """Return the links attached below ``link`` through fixed joints only, in order."""
        return self.tree.fixed_descendants(link)

    def is_prismatic(self, joint: str) -> bool:
        """Return True for a prismatic joint."""
        return bool(self.tree.joint_kind[self.tree.joint(joint)] == kernels.JOINT_PRISMATIC)

    def variable_limits(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the lower and upper limits of every movable joint, in variable order."""
        return self.tree.variable_lower.copy(), self.tree.variable_upper.copy()
