# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Per-joint velocity, acceleration and jerk limits of an executed trajectory."""

from dataclasses import dataclass
from typing import Sequence, Union

import numpy as np

from ..exceptions import ParameterError

Scalars = Union[float, Sequence[float], np.ndarray]


def _per_joint(name: str, value: Scalars, dof: int) -> np.ndarray:
    """Return ``value`` (a scalar or one per joint) as a read-only positive (dof,) array."""
    array = np.array(value, dtype=float).reshape(-1)
    if array.size == 1:
        array = np.full(dof, float(array[0]))
    if array.shape != (dof,):
        raise ParameterError(f'{name}: expected a scalar or {dof} values, got {array.size}')
    if not np.all(np.isfinite(array)) or np.any(array <= 0.0):
        raise ParameterError(f'{name}: every limit must be finite and positive, got '
                             f'{array.tolist()}')
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class JointLimits:
    """Symmetric per-joint limits that a trajectory keeps at every instant."""

    velocity: np.ndarray  # (n,) [rad/s or m/s]
    acceleration: np.ndarray  # (n,) [rad/s^2 or m/s^2]
    jerk: np.ndarray  # (n,) [rad/s^3 or m/s^3]

    def __post_init__(self):
        """Validate the three arrays and freeze them (shape (n,), finite, positive)."""
        dof = np.array(self.velocity, dtype=float).reshape(-1).size
        if dof == 0:
            raise ParameterError('velocity: at least one joint is needed')
        for name in ('velocity', 'acceleration', 'jerk'):
            object.__setattr__(self, name, _per_joint(name, getattr(self, name), dof))

    @classmethod
    def from_parameters(cls, urdf_velocity: Scalars, velocity_scaling: float,
                        acceleration: Scalars, jerk: Scalars) -> 'JointLimits':
        """Return the limits the planner parameters give.

        Args:
            urdf_velocity: the URDF's velocity limits (n,) of the planned joints.
            velocity_scaling: fraction of them the trajectory uses, in (0, 1].
            acceleration: one limit for every joint or one per joint.
            jerk: one limit for every joint or one per joint.

        Raises:
            ParameterError: a value of the wrong count, or not finite and positive, or a
                scaling outside (0, 1].
        """
        if not 0.0 < float(velocity_scaling) <= 1.0:
            raise ParameterError(f'velocity_scaling must be in (0, 1], got {velocity_scaling}')
        velocity = np.array(urdf_velocity, dtype=float).reshape(-1) * float(velocity_scaling)
        dof = velocity.size
        return cls(velocity, _per_joint('acceleration', acceleration, dof),
                   _per_joint('jerk', jerk, dof))

    @property
    def dof(self) -> int:
        """Return the number of joints."""
        return int(self.velocity.size)


def joint_limits(model, params) -> JointLimits:
    """Return the limits of a planning model's trajectories under a parameter set.

    Args:
        model: a RobotModel (its planned joints' URDF velocity limits).
        params: PlannerParameters (velocity_scaling, acceleration and jerk limits).
    """
    return JointLimits.from_parameters(
        model.velocity_limits, params.velocity_scaling,
        params.acceleration_limits or params.acceleration_limit,
        params.jerk_limits or params.jerk_limit)
