# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Attractive and repulsive workspace potentials: value and force side by side.

Pure functions of arrays, vectorized over control points (docs/METHOD.md, "Potentials and
workspace forces"). Forces are ``F = -grad U``. The ``*_terms`` cores are compiled with
numba, so the descent's compiled field (``kernels.descent_field``) uses the same formulas.
"""

import math
from typing import Tuple

import numba
import numpy as np


def attractive(error: np.ndarray, gain: np.ndarray, switch_distance: float
               ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the quadratic-near, conic-far attractive potential of control points.

    Args:
        error: ``a_i(q) - a_i(q_final)`` per point (P, 3) [m].
        gain: ζ_i ≥ 0 per point (P,), or one for all.
        switch_distance: d [m], where the potential switches from quadratic to conic.

    Returns:
        U (P,) and F (P, 3); value and gradient are continuous at ``‖e‖ = d``.
    """
    error = np.ascontiguousarray(error, dtype=float).reshape(-1, 3)
    gain = np.broadcast_to(np.asarray(gain, float), (len(error),)).copy()
    return attractive_terms(error, gain, float(switch_distance))


@numba.njit(cache=True)
def attractive_terms(error, gain, switch_distance):
    """Compute ``attractive`` on (P, 3) errors and (P,) gains: the descent's field calls it.

    Per point, with m = min(‖e‖, d): U = ζ m (‖e‖ - m/2), i.e. ζ‖e‖²/2 near the goal and
    ζ d ‖e‖ - ζ d²/2 far from it; F = -ζ e near, -ζ d e / ‖e‖ far.
    """
    count = error.shape[0]
    U = np.empty(count)
    F = np.empty((count, 3))
    for p in range(count):
        norm = math.sqrt(error[p, 0] ** 2 + error[p, 1] ** 2 + error[p, 2] ** 2)
        m = min(norm, switch_distance)
        U[p] = gain[p] * m * (norm - 0.5 * m)
        scale = gain[p] if norm <= switch_distance else switch_distance * gain[p] / norm
        for i in range(3):
            F[p, i] = -scale * error[p, i]
    return U, F


def repulsive(distance: np.ndarray, direction: np.ndarray, gain: np.ndarray,
              influence: np.ndarray, min_distance: float = 1e-4
              ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the repulsive potential of control points from their nearest obstacle points.

    Args:
        distance: ρ per point (P,) [m]; values at or below ``min_distance`` (contact or
            penetration) are evaluated at ``min_distance``, so the force stays finite and
            points away from the obstacle.
        direction: ∇ρ per point (P, 3): unit vectors from the obstacle point toward the
            control point.
        gain: η per point (P,).
        influence: ρ0 per point (P,) [m]; beyond it the potential and force are zero.
        min_distance: floor of ρ [m].

    Returns:
        U (P,) and F (P, 3).
    """
    distance = np.ascontiguousarray(distance, dtype=float).reshape(-1)
    count = len(distance)
    return repulsive_terms(
        distance, np.ascontiguousarray(direction, dtype=float).reshape(-1, 3),
        np.broadcast_to(np.asarray(gain, float), (count,)).copy(),
        np.broadcast_to(np.asarray(influence, float), (count,)).copy(), float(min_distance))


@numba.njit(cache=True)
def repulsive_terms(distance, direction, gain, influence, min_distance):
    """Compute ``repulsive`` on (P,) arrays and (P, 3) directions (see attractive_terms)."""
    count = distance.shape[0]
    U = np.zeros(count)
    F = np.zeros((count, 3))
    for p in range(count):
        rho = max(distance[p], min_distance)
        if rho <= influence[p]:
            inverse_gap = 1.0 / rho - 1.0 / influence[p]
            U[p] = 0.5 * gain[p] * inverse_gap ** 2
            magnitude = gain[p] * inverse_gap / rho ** 2
            for i in range(3):
                F[p, i] = magnitude * direction[p, i]
    return U, F
