# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""URDF text into a frozen kinematic tree: topologically sorted joint and link arrays.

Names are frame-explicit: ``T_world_link`` maps link coordinates to the root link's frame
(called *world* here: the planning frame), ``p_world_point`` is a point in that frame.
"""

from dataclasses import dataclass
import io
from typing import Dict, List, Tuple
from xml.etree import ElementTree

import numpy as np
import yourdfpy

from .. import kernels
from ..exceptions import UnknownJointError, UrdfError
from ..resources import resolve_uri

FIXED, REVOLUTE, PRISMATIC = kernels.JOINT_FIXED, kernels.JOINT_REVOLUTE, kernels.JOINT_PRISMATIC
_KINDS = {'fixed': FIXED, 'revolute': REVOLUTE, 'continuous': REVOLUTE, 'prismatic': PRISMATIC}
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


@dataclass(frozen=True, eq=False)
class KinematicTree:
    """A URDF's links and joints as arrays; joints in depth-first order, parents first.

    Joint arrays have one row per URDF joint (J); variables are the movable joints (V), in
    joint order.
    """

    name: str
    root_link: str
    link_names: Tuple[str, ...]  # (L,), the root first
    link_indices: Dict[str, int]
    joint_names: Tuple[str, ...]  # (J,)
    joint_parent: np.ndarray  # (J,) parent link index
    joint_child: np.ndarray  # (J,) child link index
    joint_origin: np.ndarray  # (J, 4, 4) T_parent_joint
    joint_axis: np.ndarray  # (J, 3) unit axes
    joint_kind: np.ndarray  # (J,) FIXED, REVOLUTE or PRISMATIC
    joint_variable: np.ndarray  # (J,) variable index, -1 for fixed joints
    link_parent_joint: np.ndarray  # (L,) joint whose child is the link, -1 for the root
    variable_names: Tuple[str, ...]  # (V,)
    variable_indices: Dict[str, int]
    variable_lower: np.ndarray  # (V,) [rad or m], -inf when unlimited
    variable_upper: np.ndarray  # (V,)
    variable_velocity: np.ndarray  # (V,) [rad/s or m/s]
    variable_moves_link: np.ndarray  # (L, V) booleans
    variable_revolute: np.ndarray  # (V,) booleans
    mimic: Dict[str, Tuple[str, float, float]]  # name: (master, multiplier, offset)
    kinematics: tuple  # constants of kernels.forward_kinematics after Q, A and b
    collision_elements: Tuple[CollisionElement, ...]

    def link_index(self, link: str) -> int:
        """Return the index of ``link`` in ``link_names``; raise UrdfError for an unknown one."""
        try:
            return self.link_indices[link]
        except KeyError:
            raise UrdfError(f'robot {self.name!r} has no link {link!r}') from None

    def joint(self, joint: str) -> int:
        """Return the index of a URDF joint; raise UnknownJointError for an unknown one."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise UnknownJointError(f'robot {self.name!r} has no joint {joint!r}') from None

    def adjacent_link_pairs(self):
        """Return the pairs of links joined directly by a joint (names, parent first)."""
        return {(self.link_names[p], self.link_names[c])
                for p, c in zip(self.joint_parent, self.joint_child)}

    def joint_offset_bound(self, joint: int) -> float:
        """Return a bound of the distance from a joint's parent link origin to its child's [m]."""
        step = float(np.linalg.norm(self.joint_origin[joint][:3, 3]))
        if self.joint_kind[joint] == PRISMATIC:
            var = self.joint_variable[joint]
            step += max(abs(self.variable_lower[var]), abs(self.variable_upper[var]))
        return step

    def root_distances(self) -> np.ndarray:
        """Return per link (L,) a bound of its origin's distance from the root's, any q.

        The joint offsets along the path from the root, plus the whole travel of prismatic
        joints on it.
        """
        distance = np.zeros(len(self.link_names))
        for j in range(len(self.joint_names)):  # parents come before children
            distance[self.joint_child[j]] = distance[self.joint_parent[j]] + \
                self.joint_offset_bound(j)
        return distance

    def ancestor_links(self, link: int) -> List[int]:
        """Return the link and its ancestors up to the root, as link indices."""
        chain = [link]
        while self.link_parent_joint[chain[-1]] >= 0:
            chain.append(self.joint_parent[self.link_parent_joint[chain[-1]]])
        return chain

    def path_joints(self, a: int, b: int) -> List[int]:
        """Return the joints on the tree path between links a and b (indices)."""
        ancestors_a, ancestors_b = self.ancestor_links(a), self.ancestor_links(b)
        common = next(link for link in ancestors_a if link in set(ancestors_b))
        path = []
        for chain in (ancestors_a, ancestors_b):
            for link in chain:
                if link == common:
                    break
                path.append(self.link_parent_joint[link])
        return path

    def fixed_descendants(self, link: str) -> list:
        """Return the links attached below ``link`` through fixed joints only, in order."""
        out, stack = [], [self.link_index(link)]
        while stack:
            parent = stack.pop(0)
            for j in np.nonzero(self.joint_parent == parent)[0]:
                if self.joint_kind[j] == FIXED:
                    out.append(self.link_names[self.joint_child[j]])
                    stack.append(self.joint_child[j])
        return out


def load_urdf(text: str) -> 'yourdfpy.Robot':
    """Parse URDF XML text into a yourdfpy robot, meshes not loaded.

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
    return urdf.robot


def parse_kinematic_tree(robot: 'yourdfpy.Robot', package_paths=(), base_dir=None
                         ) -> KinematicTree:
    """Build the frozen tree of a parsed yourdfpy robot.

    Raises:
        UrdfError: several roots, a loop, unsupported or badly connected joints.
        ResourceError: a collision mesh that cannot be resolved.
    """
    root, order, joints = _sort_links(robot)
    link_index = {name: i for i, name in enumerate(order)}
    joint_parent = np.array([link_index[j.parent] for j in joints], dtype=int)
    joint_child = np.array([link_index[j.child] for j in joints], dtype=int)
    origins, axes = [], []
    for joint in joints:
        origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, float)
        axis = np.array([1.0, 0.0, 0.0]) if joint.axis is None else np.asarray(
            joint.axis, float)
        norm = np.linalg.norm(axis)
        if _KINDS[joint.type] != FIXED and not norm > 0.0:
            raise UrdfError(f'joint {joint.name!r} has a zero axis')
        origins.append(origin)
        axes.append(axis / norm if norm > 0 else axis)
    joint_origin = np.array(origins).reshape(-1, 4, 4)
    joint_axis = np.array(axes).reshape(-1, 3)
    joint_kind = np.array([_KINDS[j.type] for j in joints], dtype=int)
    link_parent_joint = np.full(len(order), -1, dtype=int)
    for j, child in enumerate(joint_child):
        link_parent_joint[child] = j
    movable = [j for j in joints if _KINDS[j.type] != FIXED]
    variable_names = tuple(j.name for j in movable)
    variable_index = {name: i for i, name in enumerate(variable_names)}
    joint_variable = np.array([variable_index.get(j.name, -1) for j in joints], dtype=int)
    lower, upper, velocity = _limits(movable)
    # Variable v moves link l when v's joint lies on the path root -> l.
    ancestors = np.zeros((len(order), len(movable)), dtype=bool)
    for link in range(1, len(order)):
        joint = link_parent_joint[link]
        ancestors[link] = ancestors[joint_parent[joint]]
        if joint_variable[joint] >= 0:
            ancestors[link, joint_variable[joint]] = True
    return KinematicTree(
        robot.name, root, tuple(order), link_index, tuple(j.name for j in joints),
        joint_parent, joint_child, joint_origin, joint_axis, joint_kind, joint_variable,
        link_parent_joint, variable_names, variable_index, lower, upper, velocity, ancestors,
        joint_kind[joint_variable >= 0] == REVOLUTE, _mimic(movable, variable_index),
        _kinematics_constants(joint_parent, joint_child, joint_origin, joint_axis, joint_kind,
                              joint_variable),
        _collision_elements(robot, package_paths, base_dir))


def _sort_links(robot):
    """Return the root link, the links in depth-first preorder and the joints in that order."""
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
    order, joints = [roots[0]], []
    # Siblings in document order: parents come before children.
    stack = list(reversed(children.get(roots[0], [])))
    while stack:
        joint = stack.pop()
        joints.append(joint)
        order.append(joint.child)
        stack.extend(reversed(children.get(joint.child, [])))
    if len(order) != len(link_names):
        raise UrdfError('the URDF joints do not connect every link to the root')
    return roots[0], order, joints


def _limits(movable):
    """Return the lower, upper and velocity limits of the movable joints (V,) each."""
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
    return np.array(lower), np.array(upper), np.array(velocity)


def _mimic(movable, variable_index):
    """Return the mimic relations: name: (master, multiplier, offset)."""
    mimic = {}
    for joint in movable:
        if joint.mimic is not None:
            if joint.mimic.joint not in variable_index:
                raise UrdfError(f'joint {joint.name!r} mimics {joint.mimic.joint!r}, '
                                f'which is not a movable joint')
            mimic[joint.name] = (
                joint.mimic.joint,
                1.0 if joint.mimic.multiplier is None else float(joint.mimic.multiplier),
                0.0 if joint.mimic.offset is None else float(joint.mimic.offset))
    return mimic


def _kinematics_constants(joint_parent, joint_child, joint_origin, joint_axis, joint_kind,
                          joint_variable) -> tuple:
    """Return the constants of the compiled forward kinematics (``kernels.forward_kinematics``)."""
    J = len(joint_kind)
    movable = np.nonzero(joint_kind != FIXED)[0]
    movable_variable = joint_variable[movable]
    movable_is_prismatic = (joint_kind[movable] == PRISMATIC).astype(float)
    # Revolute: origin_R @ R(axis, a) = B0 + cos(a) B1 + sin(a) B2 (Rodrigues' formula,
    # R = k kᵀ + cos(a) (I - k kᵀ) + sin(a) [k]x, premultiplied by the joint origin).
    k = joint_axis
    origin = joint_origin[:, :3, :3]
    outer = k[:, :, None] * k[:, None, :]
    cross = np.zeros((J, 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    cross[:, 1, 0], cross[:, 2, 0], cross[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    # World joint axes and origins are read from the child links, in variable order.
    order = np.argsort(joint_variable[movable])
    return (joint_parent, joint_child, np.maximum(joint_variable, 0), joint_kind,
            np.ascontiguousarray(joint_origin), origin @ outer, origin - origin @ outer,
            origin @ cross, (origin @ k[:, :, None])[:, :, 0],
            joint_child[movable][order], joint_axis[movable][order],
            movable_variable[order], movable_is_prismatic[order])


def _collision_elements(robot, package_paths, base_dir) -> Tuple[CollisionElement, ...]:
    """Return every link's ``<collision>`` elements, in document order."""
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
                path = resolve_uri(geometry.mesh.filename, package_paths, base_dir)
                elements.append(CollisionElement(link.name, 'mesh', T, mesh_path=path,
                                                 mesh_scale=tuple(float(s) for s in scale)))
    return tuple(elements)
