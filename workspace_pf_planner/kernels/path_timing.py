# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Compiled time-optimal path timing by reachability analysis (TOPP-RA).

The method of toppra (Pham and Pham, 2018), specialised to joint velocity and acceleration
limits: on each grid interval the path acceleration u is constant, so x = ṡ² grows by
2 Δ u; the acceleration limits hold at both ends of the interval (toppra's "interpolation"
discretisation). A backward pass finds, at every grid point, the interval of x from which
the path end can still be reached at rest; a forward pass from rest then takes the largest
u that stays inside those intervals. Each stage is a linear program in (u, x) with a few
dozen half-planes, solved exactly by eliminating u. toppra's own stage solver is Python and
sets the planning time of a trajectory; this computes the same law.
"""

import numba
import numpy as np

# Coefficients smaller than this are taken as zero (the half-plane then bounds x alone).
_TINY = 1e-12


@numba.njit(cache=True, nogil=True)
def _stage_rows(constraints, i):
    """Return the half-planes alpha u + beta x <= gamma of stage i (without the next set)."""
    first, second = constraints.first, constraints.second
    step = constraints.steps[i]
    n = first.shape[1]
    alpha = np.empty(4 * n + 2)
    beta = np.empty(4 * n + 2)
    gamma = np.empty(4 * n + 2)
    for k in range(n):
        limit = constraints.acceleration[k]
        # |q'_i u + q''_i x| <= a at the start of the interval...
        a0, b0 = first[i, k], second[i, k]
        # ...and at its end, where x has become x + 2 step u.
        a1, b1 = first[i + 1, k] + 2.0 * step * second[i + 1, k], second[i + 1, k]
        alpha[4 * k], beta[4 * k], gamma[4 * k] = a0, b0, limit
        alpha[4 * k + 1], beta[4 * k + 1], gamma[4 * k + 1] = -a0, -b0, limit
        alpha[4 * k + 2], beta[4 * k + 2], gamma[4 * k + 2] = a1, b1, limit
        alpha[4 * k + 3], beta[4 * k + 3], gamma[4 * k + 3] = -a1, -b1, limit
    # 0 <= x <= the velocity's bound here.
    alpha[4 * n], beta[4 * n], gamma[4 * n] = 0.0, 1.0, constraints.max_square_speed[i]
    alpha[4 * n + 1], beta[4 * n + 1], gamma[4 * n + 1] = 0.0, -1.0, 0.0
    return alpha, beta, gamma


@numba.njit(cache=True, nogil=True)
def _x_interval(alpha, beta, gamma):
    """Return the interval of x over which some u satisfies every half-plane (lo > hi: none).

    Fourier-Motzkin: each pair of an upper bound of u (alpha > 0) and a lower one
    (alpha < 0) gives one half-line of x; the half-planes without u give the others.
    """
    lo, hi = -np.inf, np.inf
    m = len(alpha)
    for j in range(m):
        if abs(alpha[j]) <= _TINY:
            if abs(beta[j]) <= _TINY:
                if gamma[j] < -1e-9:
                    return np.inf, -np.inf
            elif beta[j] > 0.0:
                hi = min(hi, gamma[j] / beta[j])
            else:
                lo = max(lo, gamma[j] / beta[j])
            continue
        if alpha[j] < 0.0:
            continue
        for k in range(m):
            if alpha[k] >= -_TINY:
                continue
            # u <= (gamma_j - beta_j x) / alpha_j and u >= (gamma_k - beta_k x) / alpha_k.
            slope = beta[k] / alpha[k] - beta[j] / alpha[j]
            offset = gamma[j] / alpha[j] - gamma[k] / alpha[k]
            # The lower bound under the upper one: slope x + offset >= 0.
            if abs(slope) <= _TINY:
                if offset < -1e-9:
                    return np.inf, -np.inf
            elif slope > 0.0:
                lo = max(lo, -offset / slope)
            else:
                hi = min(hi, -offset / slope)
    return lo, hi


@numba.njit(cache=True, nogil=True)
def _largest_u(alpha, beta, gamma, x):
    """Return the largest u that every half-plane allows at this x, and the smallest."""
    upper, lower = np.inf, -np.inf
    for j in range(len(alpha)):
        if alpha[j] > _TINY:
            upper = min(upper, (gamma[j] - beta[j] * x) / alpha[j])
        elif alpha[j] < -_TINY:
            lower = max(lower, (gamma[j] - beta[j] * x) / alpha[j])
    return upper, lower


@numba.njit(cache=True, nogil=True)
def time_optimal_squared_speeds(constraints):
    """Return x = ṡ² (N + 1,) at the grid points, at rest at both ends; empty if infeasible."""
    count = len(constraints.steps)
    controllable = np.zeros((count + 1, 2))  # rows [lo, hi] of x
    for i in range(count - 1, -1, -1):
        alpha, beta, gamma = _stage_rows(constraints, i)
        step = constraints.steps[i]
        m = len(alpha)
        rows_a = np.empty(m + 2)
        rows_b = np.empty(m + 2)
        rows_g = np.empty(m + 2)
        rows_a[:m], rows_b[:m], rows_g[:m] = alpha, beta, gamma
        # The next grid point's x = x + 2 step u lies in its controllable set.
        rows_a[m], rows_b[m], rows_g[m] = 2.0 * step, 1.0, controllable[i + 1, 1]
        rows_a[m + 1], rows_b[m + 1], rows_g[m + 1] = (
            -2.0 * step, -1.0, -controllable[i + 1, 0])
        lo, hi = _x_interval(rows_a, rows_b, rows_g)
        lo = max(lo, 0.0)
        if hi < lo - 1e-9:
            return np.empty(0)
        controllable[i, 0], controllable[i, 1] = lo, max(hi, lo)
    x = np.zeros(count + 1)
    for i in range(count):
        alpha, beta, gamma = _stage_rows(constraints, i)
        step = constraints.steps[i]
        upper, lower = _largest_u(alpha, beta, gamma, x[i])
        upper = min(upper, (controllable[i + 1, 1] - x[i]) / (2.0 * step))
        lower = max(lower, (controllable[i + 1, 0] - x[i]) / (2.0 * step))
        u = max(upper, lower) if upper < lower else upper
        x[i + 1] = min(max(x[i] + 2.0 * step * u, controllable[i + 1, 0]),
                       controllable[i + 1, 1])
    x[count] = 0.0
    return x
