# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The compiled goal-configuration descent of a pose goal: the tool's attraction alone.

Each seed descends on the attractive forces of the tool's points only (no repulsion, no
contact checks: only the end serves, and the caller checks it), by the descent's damped
metric step (M + λI)⁻¹ τ with M = Σ ζ JᵀJ: damped least squares, "IK by the same forces".
"""

import math

import numba
import numpy as np

from .descent import clamp_at_limits, pose_errors
from .kinematics import forward_kinematics, variable_jacobian


@numba.njit(cache=True, nogil=True)
def _step_at_limits(q, damped, tau, lower, upper):
    """Return the damped step, solved again without the joints it pushes past their limits."""
    step = np.linalg.solve(damped, tau)
    clamp_at_limits(step, q, damped, tau, lower, upper)
    return step


@numba.njit(cache=True, nogil=True)
def pose_seed_descents(Q, kinematics, jacobians, link, local, targets, gain,
                       switch_distance, damping, max_step, iterations, rotation, position,
                       position_tolerance, orientation_tolerance, lower, upper):
    """Descend every row of Q (S, n) in place on the tool points' attraction.

    ``local`` (P, 3): the tool's points in ``link``'s frame; ``targets`` (P, 3) [m]: where
    the pose puts them. The force on each point is the attractive force of the field
    (ζ e within ``switch_distance`` d of the target, ζ d e/‖e‖ beyond). A step is
    (M + λI)⁻¹ τ with λ = min(``damping``, ζ Σ‖e‖²) (Gauss-Newton's step near the pose,
    where a fixed λ slows the last millimetres), solved again without the joints it pushes
    past a limit, cut to
    ``max_step`` [rad], clipped to the limits. A row stops where the link's pose is within
    both tolerances (the angle unweighed when ``orientation_tolerance`` is inf), or after
    ``iterations`` steps.

    Returns:
        (S,) booleans: the rows that reached the pose.
    """
    S, n = Q.shape
    P = local.shape[0]
    A = jacobians.A
    moves = jacobians.moves[link]
    V = A.shape[0]
    reached = np.zeros(S, dtype=np.bool_)
    Jv = np.empty((3, V))
    Qk = np.empty((1, n))
    for s in range(S):
        for i in range(n):
            Qk[0, i] = Q[s, i]
        for _ in range(iterations + 1):
            T, z, o = forward_kinematics(Qk, kinematics)
            F = T[0, link]
            position_error, angle = pose_errors(F, rotation, position)
            if position_error <= position_tolerance and angle <= orientation_tolerance:
                reached[s] = True
                break
            tau = np.zeros(n)
            metric = np.zeros((n, n))
            squared = 0.0
            for p in range(P):
                point = np.empty(3)
                for r in range(3):
                    point[r] = F[r, 0] * local[p, 0] + F[r, 1] * local[p, 1] + \
                        F[r, 2] * local[p, 2] + F[r, 3]
                error = targets[p] - point
                norm = math.sqrt(error[0] ** 2 + error[1] ** 2 + error[2] ** 2)
                squared += norm * norm
                scale = gain if norm <= switch_distance else gain * switch_distance / norm
                variable_jacobian(Jv, z[0], o[0], moves, jacobians.revolute, point)
                J = Jv @ A  # (3, n)
                for i in range(n):
                    for r in range(3):
                        tau[i] += J[r, i] * scale * error[r]
                    for k in range(n):
                        for r in range(3):
                            metric[i, k] += gain * J[r, i] * J[r, k]
            for i in range(n):
                metric[i, i] += min(damping, gain * squared)
            step = _step_at_limits(Qk[0], metric, tau, lower, upper)
            size = math.sqrt(np.sum(step * step))
            if not size > 1e-12:
                break
            if size > max_step:
                step *= max_step / size
            for i in range(n):
                Qk[0, i] = min(max(Qk[0, i] + step[i], lower[i]), upper[i])
        for i in range(n):
            Q[s, i] = Qk[0, i]
    return reached
