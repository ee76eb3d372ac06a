# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planning geometry of a goal, kept while the next goal can plan with it.

A geometry is keyed by its structure (model, planned joints, self-collision settings, SRDF
pairs) and the held joints' values; the self-collision pairs sampled for one structure also
serve held values nearby, since sampling them is the costly part of a build.
"""

import time
from typing import Any, Dict, FrozenSet, List, NamedTuple, Optional, Tuple

from ..collision.robot_geometry import RobotGeometry
from ..model.robot_model import RobotModel
from .goals import Goal

# Held joints whose values change less than this keep the robot geometry [rad or m].
HELD_TOLERANCE = 1e-6
# Held joints within this of the values the self-collision pairs were sampled at keep those
# pairs [rad or m]: the pairs left out touch in every sampled configuration, so a small move
# carries their parts rigidly together rather than parting them.
PAIR_REUSE_TOLERANCE = 1e-3


class GeometryKey(NamedTuple):
    """What a planning geometry is built from, and the planned and held joints it means."""

    key: Tuple[Any, Tuple]  # (structure, rounded held values): equal keys, equal geometry
    planned: Tuple[str, ...]
    held: Dict[str, float]


def geometry_key(goal: Goal) -> GeometryKey:
    """Return the key of a goal's planning geometry, with its planned joints and held values."""
    params, base = goal.params, goal.model
    # The node's models are parsed with the default planned joints (every actuated non-mimic
    # joint), the ones an empty planned_joints asks for.
    planned = params.planned_joints or base.joint_names
    held = {}
    for name in base.variable_names:
        if name not in planned and name not in base.mimic and name in goal.state:
            held[name] = goal.state[name]
    structure = (goal.model_version, tuple(planned), params.self_collision,
                 params.random_seed, tuple(sorted(goal.disabled_pairs)))
    rounded = tuple(sorted((n, round(v / HELD_TOLERANCE)) for n, v in held.items()))
    return GeometryKey((structure, rounded), planned, held)


class Sampling(NamedTuple):
    """A build that sampled its self-collision pairs, for the node to report."""

    model: RobotModel
    held: Dict[str, float]
    pairs: int  # link pairs checked for self-collision
    disabled: FrozenSet[Tuple[str, str]]  # the SRDF's
    unknown_links: List[str]  # links the SRDF names that the robot lacks
    seconds: float  # the build's time [s]

    def message(self) -> str:
        """Return the log line of this build."""
        return (f'robot geometry for planned joints {list(self.model.joint_names)} (held '
                f'{self.held}): {self.pairs} self-collision link pairs checked '
                f'({len(self.disabled)} disabled by the SRDF); built in '
                f'{self.seconds * 1e3:.0f} ms')


class GeometryCache:
    """The last planning geometry, the last sampled pairs and the last key that failed.

    Not thread-safe: one planning thread uses it.
    """

    def __init__(self):
        """Start empty."""
        self.key = None
        self.geometry: Optional[RobotGeometry] = None
        # (structure, held values, link pairs) of the last self-collision sampling.
        self.sampled_pairs: Optional[Tuple[Any, Dict[str, float], Tuple]] = None
        self.unbuildable_key = None  # the last key whose build failed: goals say why

    def needs_build(self, goal: Goal) -> bool:
        """Return whether ``goal``'s geometry is neither built nor known to fail."""
        return geometry_key(goal).key not in (self.key, self.unbuildable_key)

    def failed(self, goal: Goal) -> None:
        """Remember that ``goal``'s geometry cannot be built, so it is not tried again idle."""
        self.unbuildable_key = geometry_key(goal).key

    def get(self, goal: Goal) -> Tuple[RobotModel, RobotGeometry, Optional[Sampling]]:
        """Return the planning model and geometry of ``goal``, built if the key changed.

        The third value reports a build that sampled its pairs (None otherwise).

        Raises:
            PlannerError: the geometry cannot be built.
        """
        key, planned, held = geometry_key(goal)
        if key == self.key and self.geometry is not None:
            return self.geometry.model, self.geometry, None
        model = goal.model.with_joints(planned, held)
        structure = key[0]
        pairs = self._reusable_pairs(structure, held)
        params = goal.params
        began = time.monotonic()
        self.geometry = RobotGeometry(model, goal.disabled_pairs, params.self_collision,
                                      seed=params.random_seed, checked_pairs=pairs)
        self.key = key
        if pairs is not None:
            return self.geometry.model, self.geometry, None
        self.sampled_pairs = (structure, dict(held), self.geometry.self_pairs)
        disabled = goal.disabled_pairs
        unknown = sorted({name for pair in disabled for name in pair} - set(model.link_names))
        sampling = Sampling(model, held, len(self.geometry.self_pairs), disabled, unknown,
                            time.monotonic() - began)
        return self.geometry.model, self.geometry, sampling

    def _reusable_pairs(self, structure, held: Dict[str, float]) -> Optional[Tuple]:
        """Return the sampled pairs when they were sampled for this structure near ``held``."""
        if self.sampled_pairs is None:
            return None
        sampled_structure, sampled_held, sampled = self.sampled_pairs
        if sampled_structure == structure and sampled_held.keys() == held.keys() \
                and all(abs(held[n] - v) <= PAIR_REUSE_TOLERANCE
                        for n, v in sampled_held.items()):
            return sampled
        return None
