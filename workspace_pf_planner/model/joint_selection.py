# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planned joints of a tree and the map from them to every movable joint: v = A q + b.

Held joints are constants in b; mimic joints follow their masters (through chains of mimics).
"""

import numpy as np

from ..exceptions import UnknownJointError, UrdfError
from .urdf_parser import KinematicTree


def planned_joint_names(tree: KinematicTree, planned_joints, held_positions) -> list:
    """Return the planned joints, checked: the masters of the tree when none are named."""
    variables = tree.variable_indices
    masters = [n for n in tree.variable_names if n not in tree.mimic]
    if planned_joints is None or len(planned_joints) == 0:
        planned = masters
    else:
        planned = list(planned_joints)
        for name in planned:
            if name not in variables:
                raise UnknownJointError(
                    f'planned joint {name!r} is not a movable joint of {tree.name!r} '
                    f'(movable joints: {list(tree.variable_names)})')
            if name in tree.mimic:
                raise UnknownJointError(f'joint {name!r} is a mimic joint and follows '
                                        f'{tree.mimic[name][0]!r}; plan its master instead')
        if len(set(planned)) != len(planned):
            raise UnknownJointError(f'planned joints list a joint twice: {planned}')
    for name in held_positions:
        if name not in variables:
            raise UnknownJointError(f'held joint {name!r} is not a movable joint of '
                                    f'{tree.name!r}')
    return planned


def variable_map(tree: KinematicTree, planned, held_positions):
    """Return A (V, n), b (V,) and the held positions: planned, held joints and mimics."""
    planned_index = {name: k for k, name in enumerate(planned)}
    A = np.zeros((len(tree.variable_names), len(planned)))
    b = np.zeros(len(tree.variable_names))
    held = {}
    for name in tree.variable_names:
        if name in planned_index or name in tree.mimic:
            continue
        i = tree.variable_indices[name]
        value = held_positions.get(name)
        if value is None:
            value = float(np.clip(0.0, tree.variable_lower[i], tree.variable_upper[i]))
        b[i] = float(value)
        held[name] = float(value)
    for name, k in planned_index.items():
        A[tree.variable_indices[name], k] = 1.0
    for name in tree.variable_names:
        if name not in tree.mimic:
            continue
        master, multiplier, offset = tree.mimic[name]
        seen = {name}
        while master in tree.mimic:  # A mimic of a mimic follows the first master.
            if master in seen:
                raise UrdfError(f'mimic joints form a loop through {master!r}')
            seen.add(master)
            next_master, next_multiplier, next_offset = tree.mimic[master]
            # v = m (m2 u + o2) + o = (m m2) u + (m o2 + o)
            offset = multiplier * next_offset + offset
            multiplier = multiplier * next_multiplier
            master = next_master
        i, j = tree.variable_indices[name], tree.variable_indices[master]
        A[i] = multiplier * A[j]
        b[i] = multiplier * b[j] + offset
    return A, b, held
