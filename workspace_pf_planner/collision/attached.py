# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Held objects: shapes attached to a robot link, carried in the field, checks and verification.

An attached object becomes one more collision element of its link, so everything that takes
the robot's elements (fitted and cover spheres, FCL objects, the compiled kernels, the exact
verification) moves it with the link. It collides with the world and with the rest of the
robot, except its own link and its touch links (the fingers that hold it).
"""

import copy
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..exceptions import InputError
from ..model.robot_model import RobotModel
from ..model.urdf_parser import CollisionElement
from .shapes import Obstacle


@dataclass(frozen=True)
class AttachedObject:
    """A shape held by a link: ``shape`` is posed in the link frame (T_world_obstacle)."""

    shape: Obstacle  # its pose is T_link_object
    link: str
    # Links it may touch besides its own; None: every link below ``link`` (a gripper's
    # fingers).
    touch_links: Optional[Tuple[str, ...]] = None

    @property
    def name(self) -> str:
        """Return the object's name."""
        return self.shape.name


def attach(model: RobotModel, objects: Sequence[AttachedObject]) -> RobotModel:
    """Return a copy of ``model`` whose links also carry ``objects`` as collision elements.

    Raises:
        InputError: an object on a link the robot does not have, names repeated, a touch
            link the robot does not have.
    """
    objects = tuple(objects)
    names = [o.name for o in objects]
    if len(set(names)) != len(names):
        raise InputError(f'attached object names must be unique, got {names}')
    for item in objects:
        for link in (item.link,) + tuple(item.touch_links or ()):
            if link not in model.link_names:
                raise InputError(f'attached object {item.name!r}: the robot has no link '
                                 f'{link!r}')
    objects = tuple(o if o.touch_links is not None else AttachedObject(
        o.shape, o.link, links_below(model, o.link)) for o in objects)
    held = copy.copy(model)
    elements = tuple(e for e in model.collision_elements
                     if e not in _attached_elements(model))
    base = len(elements)
    new = tuple(CollisionElement(o.link, o.shape.kind, o.shape.T_world_obstacle,
                                 tuple(o.shape.size), o.shape.radius, o.shape.length,
                                 o.shape.mesh_path, tuple(o.shape.mesh_scale))
                for o in objects)
    held.collision_elements = elements + new
    held.attached_objects = objects
    held.attached_first_element = base
    held._cache_key = None
    return held


def links_below(model: RobotModel, link: str) -> Tuple[str, ...]:
    """Return the names of every link below ``link`` in the kinematic tree."""
    tree = model.tree
    below, frontier = [], [model.link_index(link)]
    while frontier:
        parent = frontier.pop()
        children = tree.joint_child[tree.joint_parent == parent].tolist()
        below += children
        frontier += children
    return tuple(model.link_names[i] for i in below)


def _attached_elements(model: RobotModel) -> Tuple[CollisionElement, ...]:
    first = getattr(model, 'attached_first_element', None)
    return () if first is None else tuple(model.collision_elements[first:])


def attached_element_pairs(model: RobotModel, element_links: np.ndarray,
                           checked: Sequence[Tuple[int, int]]) -> List[Tuple[int, int]]:
    """Return the element pairs (i, j) an attached object adds to the self-collision checks.

    Every attached element against every element of another link, except its own link and
    its touch links, and except pairs already in ``checked`` (element pairs).

    Args:
        model: a model from ``attach`` (any other model: no pairs).
        element_links: (E,) link index of each element.
        checked: the element pairs the link pairs give.
    """
    objects = getattr(model, 'attached_objects', ())
    if not objects:
        return []
    seen = {frozenset(p) for p in checked}
    pairs = []
    first = model.attached_first_element
    for k, item in enumerate(objects):
        e = first + k
        skip = {model.link_index(item.link)} | {model.link_index(n) for n in item.touch_links}
        for other in range(first):
            if int(element_links[other]) in skip or frozenset((e, other)) in seen:
                continue
            pairs.append((other, e))
        for j in range(first, e):
            if int(element_links[j]) not in skip and frozenset((e, j)) not in seen:
                pairs.append((j, e))
    return pairs
