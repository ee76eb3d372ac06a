# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Attractive and repulsive workspace potentials: value and force side by side.

Pure functions of arrays, vectorized over control points (MATH.md, "Potentials and
workspace forces"). Forces are ``F = -grad U``.
"""

from typing import Tuple

import numpy as np


def attractive(error: np.ndarray, gain: np.ndarray, switch_distance: float
               ) -> Tuple[np.ndarray, np.ndarray]:
    """Quadratic-near, conic-far attractive potential of control points.

    Args:
        error: ``a_i(q) - a_i(q_final)`` per point (P, 3) [m].
        gain: ζ_i ≥ 0 per point (P,), or one for all.
        switch_distance: d [m], where the potential switches from quadratic to conic.

    Returns:
        U (P,) and F (P, 3); value and gradient are continuous at ``‖e‖ = d``.
    """
    error = np.asarray(error, float).reshape(-1, 3)
    gain = np.asarray(gain, float)
    norm = np.sqrt(np.add.reduce(error * error, axis=1))
    # Both branches in one expression each (a branch-wise np.where costs more than the
    # arithmetic): with m = min(‖e‖, d), U = ζ m (‖e‖ - m/2), i.e. ζ‖e‖²/2 near the goal and
    # ζ d ‖e‖ - ζ d²/2 far from it; F = -ζ e near, -ζ d e / ‖e‖ far, the smaller scale.
    m = np.minimum(norm, switch_distance)
    U = gain * m * (norm - 0.5 * m)
    scale = np.minimum(gain, switch_distance * gain / np.maximum(norm, 1e-300))
    return U, -scale[:, None] * error


def repulsive(distance: np.ndarray, direction: np.ndarray, gain: np.ndarray,
              influence: np.ndarray, min_distance: float = 1e-4
              ) -> Tuple[np.ndarray, np.ndarray]:
    """Repulsive potential of control points from their nearest obstacle points.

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
    rho = np.maximum(np.asarray(distance, float), min_distance)
    influence = np.asarray(influence, float)
    gain = np.asarray(gain, float)
    inside = rho <= influence
    inverse_gap = np.where(inside, 1.0 / rho - 1.0 / influence, 0.0)
    U = 0.5 * gain * inverse_gap ** 2
    magnitude = gain * inverse_gap / rho ** 2
    return U, magnitude[:, None] * np.asarray(direction, float).reshape(-1, 3)
