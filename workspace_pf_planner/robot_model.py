# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Robot kinematics from URDF: parsed once into arrays, then pure numpy.

Names are frame-explicit: ``T_world_link`` maps link coordinates to the root link's frame
(called *world* here: the planning frame), ``p_world_point`` is a point in that frame.
"""

from dataclasses import dataclass
import io
import os
from typing import Dict, Mapping, Optional, Sequence, Tuple
from xml.etree import ElementTree

import numpy as np
import yourdfpy

from . import kernels
from .exceptions import UnknownJointError, UrdfError
from .resources import resolve_uri

_FIXED, _REVOLUTE, _PRISMATIC = (kernels.JOINT_FIXED, kernels.JOINT_REVOLUTE,
                                 kernels.JOINT_PRISMATIC)
_KINDS = {'fixed': _FIXED, 'revolute': _REVOLUTE, 'continuous': _REVOLUTE,
          'prismatic': _PRISMATIC}
# Velocity used when a URDF joint has no <limit velocity>: slow enough to be safe [rad/s or m/s].
_DEFAULT_VELOCITY_LIMIT = 0.5


@dataclass(frozen=True)
class CollisionElement:
    """One ``<collision>`` element of a link, with its mesh file already resolved."""

    link: str
    kind: str  # 'box' | 'sphere' | 'cylinder' | 'mesh'
    T_link_geometry: np.ndarray  # (4, 4)
    size: Tuple[float, ...] = ()  # box: full extents (x, y, z) [m]
    radius: float = 0.0  # sphere, cylinder [m]
    length: float = 0.0  # cylinder, along local z [m]
    mesh_path: str = ''
    mesh_scale: Tuple[float, float, float] = (1.0, 1.0, 1.0)


class RobotModel:
    """Kinematics and limits of a URDF robot, for a chosen set of planned joints.

    The configuration ``q`` used by every method holds the planned joints only, in
    ``joint_names`` order; the other movable joints are held at ``held_positions`` and mimic
    joints follow their masters.
    """

    def __init__(self, robot: 'yourdfpy.Robot', package_paths: Sequence[str] = (),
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
        self._parse_tree(robot)
        self._parse_variables(robot)
        self.collision_elements = self._parse_collisions(robot)
        self._select_joints(planned_joints, held_positions or {})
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
        if not isinstance(text, str) or '<robot' not in text:
            raise UrdfError('the robot description is not URDF XML (no <robot> element)')
        try:  # yourdfpy silently recovers from malformed XML; a description must be well formed.
            ElementTree.fromstring(text.encode('utf-8'))
        except ElementTree.ParseError as error:
            raise UrdfError(f'the robot description is not well-formed XML: {error}') from error
        try:
            urdf = yourdfpy.URDF.load(io.BytesIO(text.encode('utf-8')), build_scene_graph=False,
                                      load_meshes=False, filename_handler=lambda name: name)
        except Exception as error:  # yourdfpy raises many kinds; all mean a bad description.
            raise UrdfError(f'cannot parse the URDF: {error}') from error
        if urdf.robot is None or not urdf.robot.links:
            raise UrdfError('the URDF has no links')
        return cls(urdf.robot, package_paths, base_dir, planned_joints, held_positions)

    def with_joints(self, planned_joints: Optional[Sequence[str]] = None,
                    held_positions: Optional[Mapping[str, float]] = None) -> 'RobotModel':
        """Return a model of the same robot with other planned joints or held positions."""
        return RobotModel(self._robot, self.package_paths, self.base_dir, planned_joints,
                          held_positions)

    def _parse_tree(self, robot) -> None:
        link_names = [link.name for link in robot.links]
        if len(set(link_names)) != len(link_names):
            raise UrdfError('the URDF has duplicate link names')
        children = {}
        child_links = set()
        for joint in robot.joints:
            if joint.type not in _KINDS:
                raise UrdfError(f'joint {joint.name!r} has unsupported type {joint.type!r} '
                                f'(supported: {sorted(_KINDS)})')
            if joint.parent not in link_names or joint.child not in link_names:
                raise UrdfError(f'joint {joint.name!r} connects unknown links '
                                f'{joint.parent!r} -> {joint.child!r}')
            if joint.child in child_links:
                raise UrdfError(f'link {joint.child!r} is the child of two joints')
            child_links.add(joint.child)
            children.setdefault(joint.parent, []).append(joint)
        roots = [name for name in link_names if name not in child_links]
        if len(roots) != 1:
            raise UrdfError(f'the URDF must have exactly one root link, found {roots}')
        self.root_link = roots[0]
        order, joints = [self.root_link], []
        # Depth-first preorder, siblings in document order: parents come before children.
        stack = list(reversed(children.get(self.root_link, [])))
        while stack:
            joint = stack.pop()
            joints.append(joint)
            order.append(joint.child)
            stack.extend(reversed(children.get(joint.child, [])))
        if len(order) != len(link_names):
            raise UrdfError('the URDF joints do not connect every link to the root')
        self.link_names = tuple(order)
        self._link_index = {name: i for i, name in enumerate(order)}
        self._joints = joints
        self._joint_parent = np.array([self._link_index[j.parent] for j in joints], dtype=int)
        self._joint_child = np.array([self._link_index[j.child] for j in joints], dtype=int)
        origins = []
        axes = []
        for joint in joints:
            origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, float)
            axis = np.array([1.0, 0.0, 0.0]) if joint.axis is None else np.asarray(
                joint.axis, float)
            norm = np.linalg.norm(axis)
            if _KINDS[joint.type] != _FIXED and not norm > 0.0:
                raise UrdfError(f'joint {joint.name!r} has a zero axis')
            origins.append(origin)
            axes.append(axis / norm if norm > 0 else axis)
        self._joint_origin = np.array(origins).reshape(-1, 4, 4)
        self._joint_axis = np.array(axes).reshape(-1, 3)
        self._joint_kind = np.array([_KINDS[j.type] for j in joints], dtype=int)
        # link_parent_joint[l]: index of the joint whose child is link l (-1 for the root).
        self._link_parent_joint = np.full(len(order), -1, dtype=int)
        for j, child in enumerate(self._joint_child):
            self._link_parent_joint[child] = j

    def _parse_variables(self, robot) -> None:
        """Index the movable joints ("variables") and their limits and mimic relations."""
        movable = [j for j in self._joints if _KINDS[j.type] != _FIXED]
        self.variable_names = tuple(j.name for j in movable)
        self._variable_index = {name: i for i, name in enumerate(self.variable_names)}
        self._joint_variable = np.array(
            [self._variable_index.get(j.name, -1) for j in self._joints], dtype=int)
        lower, upper, velocity = [], [], []
        for joint in movable:
            limit = joint.limit
            if joint.type == 'continuous':
                lower.append(-np.inf)
                upper.append(np.inf)
            else:
                lo = None if limit is None else limit.lower
                hi = None if limit is None else limit.upper
                lower.append(-np.inf if lo is None else float(lo))
                upper.append(np.inf if hi is None else float(hi))
            v = None if limit is None else limit.velocity
            velocity.append(_DEFAULT_VELOCITY_LIMIT if v is None or not v > 0 else float(v))
        self._variable_lower = np.array(lower)
        self._variable_upper = np.array(upper)
        self._variable_velocity = np.array(velocity)
        # mimic[name] = (master, multiplier, offset)
        self.mimic = {}
        for joint in movable:
            if joint.mimic is not None:
                if joint.mimic.joint not in self._variable_index:
                    raise UrdfError(f'joint {joint.name!r} mimics {joint.mimic.joint!r}, '
                                    f'which is not a movable joint')
                self.mimic[joint.name] = (
                    joint.mimic.joint,
                    1.0 if joint.mimic.multiplier is None else float(joint.mimic.multiplier),
                    0.0 if joint.mimic.offset is None else float(joint.mimic.offset))
        # Ancestors: variable v moves link l when v's joint lies on the path root -> l.
        ancestors = np.zeros((len(self.link_names), len(movable)), dtype=bool)
        for link in range(1, len(self.link_names)):
            joint = self._link_parent_joint[link]
            parent = self._joint_parent[joint]
            ancestors[link] = ancestors[parent]
            if self._joint_variable[joint] >= 0:
                ancestors[link, self._joint_variable[joint]] = True
        self._variable_moves_link = ancestors
        self._movable = np.nonzero(self._joint_kind != _FIXED)[0]
        self._movable_variable = self._joint_variable[self._movable]
        movable_kind = self._joint_kind[self._movable]
        self._movable_is_prismatic = (movable_kind == _PRISMATIC).astype(float)
        # Variable order equals the order of movable joints in self._joints.
        self._variable_revolute = self._joint_kind[self._joint_variable >= 0] == _REVOLUTE
        self._prepare_kinematics()

    def _prepare_kinematics(self) -> None:
        """Constants of the compiled forward kinematics (``kernels.forward_kinematics``)."""
        J = len(self._joints)
        # Revolute: origin_R @ R(axis, a) = B0 + cos(a) B1 + sin(a) B2 (Rodrigues' formula,
        # R = k kᵀ + cos(a) (I - k kᵀ) + sin(a) [k]x, premultiplied by the joint origin).
        k = self._joint_axis
        origin = self._joint_origin[:, :3, :3]
        outer = k[:, :, None] * k[:, None, :]
        cross = np.zeros((J, 3, 3))
        cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
        cross[:, 1, 0], cross[:, 2, 0], cross[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
        # World joint axes and origins are read from the child links, in variable order.
        order = np.argsort(self._joint_variable[self._movable])
        self._kinematics = (
            self._joint_parent, self._joint_child,
            np.maximum(self._joint_variable, 0), self._joint_kind,
            np.ascontiguousarray(self._joint_origin), origin @ outer, origin - origin @ outer,
            origin @ cross, (origin @ k[:, :, None])[:, :, 0],
            self._joint_child[self._movable][order], self._joint_axis[self._movable][order],
            self._movable_variable[order], self._movable_is_prismatic[order])

    def _kinematics_at(self, Q: np.ndarray):
        """Link poses (K, L, 4, 4), world joint axes and origins (K, V, 3) at Q (K, n)."""
        return kernels.forward_kinematics(np.ascontiguousarray(Q, dtype=float),
                                          self.kernel_kinematics)

    def _parse_collisions(self, robot):
        elements = []
        for link in robot.links:
            for collision in link.collisions:
                geometry = collision.geometry
                T = np.eye(4) if collision.origin is None else np.asarray(collision.origin, float)
                if geometry is None:
                    continue
                if geometry.box is not None:
                    elements.append(CollisionElement(link.name, 'box', T, size=tuple(
                        float(s) for s in geometry.box.size)))
                elif geometry.sphere is not None:
                    elements.append(CollisionElement(link.name, 'sphere', T,
                                                     radius=float(geometry.sphere.radius)))
                elif geometry.cylinder is not None:
                    elements.append(CollisionElement(
                        link.name, 'cylinder', T, radius=float(geometry.cylinder.radius),
                        length=float(geometry.cylinder.length)))
                elif geometry.mesh is not None:
                    scale = geometry.mesh.scale
                    if scale is None:
                        scale = (1.0, 1.0, 1.0)
                    elif np.isscalar(scale):
                        scale = (float(scale),) * 3
                    path = resolve_uri(geometry.mesh.filename, self.package_paths, self.base_dir)
                    elements.append(CollisionElement(link.name, 'mesh', T, mesh_path=path,
                                                     mesh_scale=tuple(float(s) for s in scale)))
        return tuple(elements)

    def _select_joints(self, planned_joints, held_positions) -> None:
        masters = [n for n in self.variable_names if n not in self.mimic]
        if planned_joints is None or len(planned_joints) == 0:
            planned = masters
        else:
            planned = list(planned_joints)
            for name in planned:
                if name not in self._variable_index:
                    raise UnknownJointError(
                        f'planned joint {name!r} is not a movable joint of {self.name!r} '
                        f'(movable joints: {list(self.variable_names)})')
                if name in self.mimic:
                    raise UnknownJointError(f'joint {name!r} is a mimic joint and follows '
                                            f'{self.mimic[name][0]!r}; plan its master instead')
            if len(set(planned)) != len(planned):
                raise UnknownJointError(f'planned joints list a joint twice: {planned}')
        for name in held_positions:
            if name not in self._variable_index:
                raise UnknownJointError(f'held joint {name!r} is not a movable joint of '
                                        f'{self.name!r}')
        self.joint_names = tuple(planned)
        planned_index = {name: k for k, name in enumerate(planned)}
        n, V = len(planned), len(self.variable_names)
        # Variables v = A q + b: planned joints, held joints and mimics of either.
        A = np.zeros((V, n))
        b = np.zeros(V)
        self.held_positions = {}
        for name in self.variable_names:
            if name in planned_index or name in self.mimic:
                continue
            i = self._variable_index[name]
            value = held_positions.get(name)
            if value is None:
                value = float(np.clip(0.0, self._variable_lower[i], self._variable_upper[i]))
            b[i] = float(value)
            self.held_positions[name] = float(value)
        for name, k in planned_index.items():
            A[self._variable_index[name], k] = 1.0
        for name in self.variable_names:
            if name not in self.mimic:
                continue
            master, multiplier, offset = self.mimic[name]
            seen = {name}
            while master in self.mimic:  # A mimic of a mimic follows the first master.
                if master in seen:
                    raise UrdfError(f'mimic joints form a loop through {master!r}')
                seen.add(master)
                next_master, next_multiplier, next_offset = self.mimic[master]
                # v = m (m2 u + o2) + o = (m m2) u + (m o2 + o)
                offset = multiplier * next_offset + offset
                multiplier = multiplier * next_multiplier
                master = next_master
            i, j = self._variable_index[name], self._variable_index[master]
            A[i] = multiplier * A[j]
            b[i] = multiplier * b[j] + offset
        self._A = A
        self._b = b
        idx = np.array([self._variable_index[n] for n in planned], dtype=int)
        self._planned_variables = idx
        self.lower_limits = self._variable_lower[idx].copy()
        self.upper_limits = self._variable_upper[idx].copy()
        self.velocity_limits = self._variable_velocity[idx].copy()
        for array in (self.lower_limits, self.upper_limits, self.velocity_limits, self._A,
                      self._b):
            array.setflags(write=False)

    # --- queries ------------------------------------------------------------------------

    @property
    def dof(self) -> int:
        """Number of planned joints."""
        return len(self.joint_names)

    def link_index(self, link: str) -> int:
        """Index of ``link`` in ``link_names``; raises UrdfError for an unknown link."""
        try:
            return self._link_index[link]
        except KeyError:
            raise UrdfError(f'robot {self.name!r} has no link {link!r}') from None

    def joint_index(self, joint: str) -> int:
        """Index of a planned joint in ``joint_names``."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise UnknownJointError(f'{joint!r} is not a planned joint (planned: '
                                    f'{list(self.joint_names)})') from None

    def configuration(self, positions: Mapping[str, float]) -> np.ndarray:
        """Planned-joint vector from named positions; every planned joint must be given.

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
        """Every movable joint's value (planned, held and mimic) at ``q``."""
        v = self._A @ np.asarray(q, float) + self._b
        return dict(zip(self.variable_names, v.tolist()))

    def within_limits(self, q: np.ndarray, tolerance: float = 0.0) -> bool:
        """True when every planned joint lies inside its limits (inclusive)."""
        q = np.asarray(q, float)
        return bool(np.all(q >= self.lower_limits - tolerance)
                    and np.all(q <= self.upper_limits + tolerance))

    def _forward(self, q: np.ndarray):
        """Link poses, world joint axes and world joint origins at ``q``, cached per q.

        Returns:
            T_world_link (L, 4, 4), z_world_variable (V, 3), o_world_variable (V, 3).
        """
        q = np.asarray(q, dtype=float)
        key = q.tobytes()
        if key == self._cache_key:
            return self._cache
        T, z, o = self._kinematics_at(q[None])
        self._cache_key = key
        self._cache = (T[0], z[0], o[0])
        return self._cache

    def joint_frames(self, q: np.ndarray):
        """T_world_link (L, 4, 4), world joint axes and origins (V, 3) at ``q`` (cached per q).

        With ``kernel_jacobians`` they make the point Jacobians (``points_jacobians``).
        """
        return self._forward(q)

    @property
    def kernel_kinematics(self):
        """The constants the compiled forward kinematics takes after Q: A, b, the joints."""
        return kernels.Kinematics(self._A, self._b, *self._kinematics)

    @property
    def kernel_jacobians(self):
        """The constants of point Jacobians: moves (L, V), revolute (V,), A (V, n).

        Which variables move each link, which are revolute, and the map from planned joints
        to variables: a point's Jacobian is its variable Jacobian @ A.
        """
        return kernels.Jacobians(self._variable_moves_link, self._variable_revolute, self._A)

    def link_pose_array(self, q: np.ndarray) -> np.ndarray:
        """``T_world_link`` of every link, in ``link_names`` order: (L, 4, 4)."""
        return self._forward(q)[0]

    def link_transforms(self, q: np.ndarray) -> Dict[str, np.ndarray]:
        """Link name to ``T_world_link`` (4 x 4) at planned configuration ``q``."""
        T = self._forward(q)[0]
        return {name: T[i].copy() for i, name in enumerate(self.link_names)}

    def points_jacobians(self, q: np.ndarray, link_indices: np.ndarray,
                         p_world_points: np.ndarray) -> np.ndarray:
        """Linear-velocity Jacobians of world points rigidly attached to links.

        Column k is ``z_k x (p - o_k)`` for a revolute joint and ``z_k`` for a prismatic one,
        zero for joints that do not move the point's link; mimic joints add to their master.

        Args:
            q: planned configuration (n,).
            link_indices: link of each point (P,).
            p_world_points: the points in the world frame (P, 3).

        Returns:
            (P, 3, n) Jacobians with respect to the planned joints.
        """
        _, z, o = self._forward(q)
        return kernels.point_jacobians(
            z, o, self.kernel_jacobians,
            np.asarray(link_indices, dtype=np.int64).reshape(-1),
            np.ascontiguousarray(p_world_points, dtype=float).reshape(-1, 3))

    def axis_lever_arms(self, Q: np.ndarray, link_indices: np.ndarray,
                        p_world_centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """How fast each planned joint moves spheres attached to links: (K, P, n).

        At configurations Q (K, n) with sphere centres (K, P, 3). Entry (k, p, j) bounds the
        distance of sphere p from joint j's axis (revolute: distance from the centre to the
        axis line plus the radius; prismatic: 1,
        as the joint moves every point by its own change), 0 when the joint does not move
        the sphere's link; mimic joints add to their master. |q̇| @ row bounds the sphere's
        point speeds.
        """
        _, z, o = self._kinematics_at(np.asarray(Q, float))  # (K, V, 3)
        moves = self._variable_moves_link[np.asarray(link_indices, dtype=int)]  # (P, V)
        r = p_world_centres[:, :, None, :] - o[:, None, :, :]  # (K, P, V, 3)
        z = z[:, None]
        along = r[..., 0] * z[..., 0] + r[..., 1] * z[..., 1] + r[..., 2] * z[..., 2]
        square = np.square(r[..., 0]) + np.square(r[..., 1]) + np.square(r[..., 2])
        off_axis = np.sqrt(np.maximum(square - np.square(along), 0.0)) + \
            np.asarray(radii, float)[:, None]
        levers = np.where(self._variable_revolute, off_axis, 1.0) * moves
        return levers @ np.abs(self._A)

    def point_jacobian(self, q: np.ndarray, link: str, point: Sequence[float]) -> np.ndarray:
        """Linear-velocity Jacobian (3 x n) of ``point`` (in ``link``'s frame) at ``q``."""
        index = self.link_index(link)
        T = self._forward(q)[0][index]
        p_world = T[:3, :3] @ np.asarray(point, float) + T[:3, 3]
        return self.points_jacobians(q, np.array([index]), p_world[None])[0]

    def point_position(self, q: np.ndarray, link: str, point: Sequence[float]) -> np.ndarray:
        """World position (3,) of ``point`` given in ``link``'s frame."""
        T = self._forward(q)[0][self.link_index(link)]
        return T[:3, :3] @ np.asarray(point, float) + T[:3, 3]

    def link_moved_by_planned_joints(self, link: str) -> bool:
        """True when some planned joint moves ``link``."""
        moves = self._variable_moves_link[self.link_index(link)]
        return bool(np.any(np.abs(moves.astype(float) @ self._A) > 0))

    def adjacent_link_pairs(self):
        """Pairs of links joined directly by a joint (names, parent first)."""
        return {(self.link_names[p], self.link_names[c])
                for p, c in zip(self._joint_parent, self._joint_child)}

    def root_distances(self) -> np.ndarray:
        """Per link (L,), a bound of its origin's distance from the root's in any configuration.

        The joint offsets along the path from the root, plus the whole travel of prismatic
        joints on it.
        """
        distance = np.zeros(len(self.link_names))
        for j in range(len(self._joints)):  # parents come before children
            distance[self._joint_child[j]] = distance[self._joint_parent[j]] + \
                self._joint_offset_bound(j)
        return distance

    def _joint_offset_bound(self, joint: int) -> float:
        """Bound of the distance from a joint's parent link origin to its child's [m]."""
        step = float(np.linalg.norm(self._joint_origin[joint][:3, 3]))
        if self._joint_kind[joint] == _PRISMATIC:
            var = self._joint_variable[joint]
            step += max(abs(self._variable_lower[var]), abs(self._variable_upper[var]))
        return step

    def chain_offsets(self) -> Tuple[np.ndarray, np.ndarray]:
        """Per link, the length bound of the path from each planned joint's axis origin.

        Returns:
            distance (n, L): an upper bound of the distance from planned joint k's origin to
            link l's origin over all configurations (inf when k does not move l), and
            moves (n, L) booleans.
        """
        L = len(self.link_names)
        n = self.dof
        distance = np.full((n, L), np.inf)
        moves = np.zeros((n, L), dtype=bool)
        for k, name in enumerate(self.joint_names):
            for var, var_name in enumerate(self.variable_names):
                if self._A[var, k] == 0.0:
                    continue
                joint = list(self._joint_variable).index(var)
                start = self._joint_child[joint]
                # Walk the subtree of this joint accumulating translation lengths.
                stack = [(start, 0.0)]
                while stack:
                    link, length = stack.pop()
                    distance[k, link] = min(distance[k, link], length)
                    moves[k, link] = True
                    for j in np.nonzero(self._joint_parent == link)[0]:
                        stack.append((self._joint_child[j],
                                      length + self._joint_offset_bound(j)))
        return distance, moves

    def drives_several_joints(self) -> np.ndarray:
        """Per planned joint, True when it moves more than one URDF joint (mimic joints)."""
        return np.count_nonzero(self._A, axis=0) > 1

    def moving_joints_between(self, link_a: str, link_b: str) -> int:
        """Number of joints moved by the planned joints on the tree path between two links."""
        a, b = self.link_index(link_a), self.link_index(link_b)
        path_a, path_b = [], []
        ancestors_a = self._ancestor_links(a)
        ancestors_b = self._ancestor_links(b)
        common = next(link for link in ancestors_a if link in set(ancestors_b))
        for chain, path in ((ancestors_a, path_a), (ancestors_b, path_b)):
            for link in chain:
                if link == common:
                    break
                path.append(self._link_parent_joint[link])
        count = 0
        for joint in path_a + path_b:
            var = self._joint_variable[joint]
            if var >= 0 and np.any(self._A[var] != 0.0):
                count += 1
        return count

    def _ancestor_links(self, link: int):
        chain = [link]
        while self._link_parent_joint[chain[-1]] >= 0:
            chain.append(self._joint_parent[self._link_parent_joint[chain[-1]]])
        return chain

    def sampling_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Planned-joint bounds for sampling: the limits, with ±π for unlimited joints."""
        return (np.where(np.isfinite(self.lower_limits), self.lower_limits, -np.pi),
                np.where(np.isfinite(self.upper_limits), self.upper_limits, np.pi))

    def child_link(self, joint: str) -> str:
        """The child link of a joint of the URDF."""
        for j, candidate in enumerate(self._joints):
            if candidate.name == joint:
                return self.link_names[self._joint_child[j]]
        raise UnknownJointError(f'robot {self.name!r} has no joint {joint!r}')

    def fixed_descendants(self, link: str) -> list:
        """Links attached below ``link`` through fixed joints only (tool frames), in order."""
        out, stack = [], [self.link_index(link)]
        while stack:
            parent = stack.pop(0)
            for j in np.nonzero(self._joint_parent == parent)[0]:
                if self._joint_kind[j] == _FIXED:
                    out.append(self.link_names[self._joint_child[j]])
                    stack.append(self._joint_child[j])
        return out

    def is_prismatic(self, joint: str) -> bool:
        """True for a prismatic joint."""
        for j, candidate in enumerate(self._joints):
            if candidate.name == joint:
                return bool(self._joint_kind[j] == _PRISMATIC)
        raise UnknownJointError(f'robot {self.name!r} has no joint {joint!r}')

    def variable_limits(self) -> Tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits of every movable joint, in ``variable_names`` order."""
        return self._variable_lower.copy(), self._variable_upper.copy()

    def link_pose_batch(self, Q: np.ndarray) -> np.ndarray:
        """``T_world_link`` for many configurations at once: (K, n) -> (K, L, 4, 4).

        A densely interpolated motion costs little more than one configuration.
        """
        return self._kinematics_at(np.asarray(Q, dtype=float).reshape(-1, self.dof))[0]
