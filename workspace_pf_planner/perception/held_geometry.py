# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planning geometry of a robot that holds objects, built once per geometry and objects.

The held objects become collision elements of their links (``collision.attached``); the
robot's self-collision pairs are the ones its plain geometry sampled, so attaching costs a
rebuild of the shapes' arrays, not another sampling.
"""

from typing import Optional, Sequence, Tuple

from ..collision.attached import attach, AttachedObject
from ..collision.robot_geometry import RobotGeometry
from ..model.robot_model import RobotModel
from ..params import PlannerParameters


class HeldGeometry:
    """The last geometry with held objects. Not thread-safe: one planning thread uses it."""

    def __init__(self):
        """Start without one."""
        self._key: Optional[Tuple[RobotGeometry, Tuple[AttachedObject, ...]]] = None
        self._value: Optional[Tuple[RobotModel, RobotGeometry]] = None

    def get(self, geometry: RobotGeometry, objects: Sequence[AttachedObject],
            disabled_pairs, params: PlannerParameters) -> Tuple[RobotModel, RobotGeometry]:
        """Return the model and geometry of ``geometry``'s robot holding ``objects``.

        Args:
            geometry: the plain planning geometry (its model has the planned joints).
            objects: the held objects; empty: ``geometry`` itself.
            disabled_pairs: the SRDF's disabled link pairs.
            params: the planner parameters (self-collision on or off).

        Raises:
            InputError: an object on a link the model lacks, or repeated names.
        """
        objects = tuple(objects)
        if not objects:
            return geometry.model, geometry
        if self._key is not None and self._key[0] is geometry and \
                len(self._key[1]) == len(objects) and \
                all(a is b for a, b in zip(self._key[1], objects)):
            return self._value
        model = attach(geometry.model, objects)
        held = RobotGeometry(model, disabled_pairs, params.self_collision,
                             seed=params.random_seed, checked_pairs=geometry.self_pairs)
        self._key, self._value = (geometry, objects), (model, held)
        return self._value
