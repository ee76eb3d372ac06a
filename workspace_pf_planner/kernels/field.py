# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The compiled potential field: τ, U and the metric M at a configuration.

τ = Σ_i J_iᵀ F_att,i + Σ_j J_jᵀ F_rep,j (+ the joint-space pull), M = Σ_i ζ_i J_iᵀ J_i (+ its
gain times I), with the forces of ``potentials`` and the Jacobians of ``kinematics``.
"""

import numba
import numpy as np

from .arrays import RepulsiveRows
from .kinematics import variable_jacobian, world_points
from .sphere_distances import (point_obstacle_proximities, sphere_obstacle_proximities,
                               sphere_self_proximities)
from . import potentials


@numba.njit(cache=True)
def _add_point_terms(J, tau, metric, z, o, moves, revolute, point, force, weight):
    """Add J_pᵀ F_p to ``tau`` and weight J_pᵀ J_p to ``metric`` (both over variables)."""
    variable_jacobian(J, z, o, moves, revolute, point)
    V = z.shape[0]
    for v in range(V):
        tau[v] += J[0, v] * force[0] + J[1, v] * force[1] + J[2, v] * force[2]
    if weight != 0.0:
        for v in range(V):
            for w in range(V):
                metric[v, w] += weight * (J[0, v] * J[0, w] + J[1, v] * J[1, w] +
                                          J[2, v] * J[2, w])


@numba.njit(cache=True, nogil=True)
def descent_field(q, T, z, o, field, rows):
    """τ (n,), U and the metric M (n, n) of the workspace potential at ``q``.

    Jacobians over the joint variables are mapped to the planned joints by ``A`` (τ = Aᵀ
    τ_v, M = Aᵀ M_v A: held joints drop out, mimic joints add to their master). ``T``,
    ``z``, ``o``: link poses, world joint axes and origins at q; ``field``: a ``Field``
    bundle (its goal, Jacobians, attractive points and gains); ``rows``: a
    ``RepulsiveRows`` bundle, the floating and fixed repulsive points with their ρ, ∇ρ, η
    and ρ0.
    """
    n = q.shape[0]
    A, moves, revolute = field.A, field.moves, field.revolute
    V = A.shape[0]
    attractive = field.attractive
    p_attractive = world_points(T, attractive.links, attractive.local)
    U_att, F_att = potentials.attractive_terms(p_attractive - attractive.goal_positions,
                                               attractive.gains, field.switch_distance)
    U_rep, F_rep = potentials.repulsive_terms(rows.distances, rows.directions, rows.gains,
                                              rows.influences, field.min_distance)
    U = U_att.sum() + U_rep.sum()
    tau_v = np.zeros(V)
    metric_v = np.zeros((V, V))
    J = np.empty((3, V))
    for p in range(attractive.links.shape[0]):
        _add_point_terms(J, tau_v, metric_v, z, o, moves[attractive.links[p]], revolute,
                         p_attractive[p], F_att[p], attractive.gains[p])
    for p in range(rows.links.shape[0]):
        _add_point_terms(J, tau_v, metric_v, z, o, moves[rows.links[p]], revolute,
                         rows.points[p], F_rep[p], 0.0)
    tau = np.zeros(n)
    metric = np.zeros((n, n))
    for i in range(n):
        for v in range(V):
            tau[i] += A[v, i] * tau_v[v]
    for v in range(V):
        for w in range(V):
            if metric_v[v, w] != 0.0:
                for i in range(n):
                    for k in range(n):
                        metric[i, k] += A[v, i] * metric_v[v, w] * A[w, k]
    joint_gain, q_goal = field.joint_gain, field.q_goal
    if joint_gain > 0.0:
        for i in range(n):
            error = q_goal[i] - q[i]
            tau[i] += joint_gain * error
            metric[i, i] += joint_gain
            U += 0.5 * joint_gain * error * error
    return tau, U, metric


@numba.njit(cache=True, nogil=True)
def sphere_descent_field(q, T, z, o, field, extra):
    """``descent_field`` with the floating repulsive points measured on the fitted spheres.

    One call per field evaluation: the sphere distances to the obstacles
    (``sphere_obstacle_proximities``) and, with self-collision on, between checked link pairs
    (``sphere_self_proximities``, both links pushed apart), the fixed repulsive points
    against the analytic obstacles, then τ, U and M. ``T``, ``z``, ``o``: link poses, world
    joint axes and origins at q; ``field``: a ``Field`` bundle, ``PotentialField.kernel_field``
    (without ``floating``, the sphere distances only find the pairs that may touch);
    ``extra``: the ``RepulsiveRows`` measured by the caller (mesh obstacles).

    Returns τ, U, M and the pairs that may touch: (elements, obstacles) and checked pairs.
    """
    obstacles, cutoff, obstacle_gain = field.obstacles, field.cutoff, field.obstacle_gain
    self_cutoff, self_gain = field.self_cutoff, field.self_gain
    near = sphere_obstacle_proximities(T, field.spheres, obstacles, field.grid, cutoff)
    near_links, near_obstacles, near_distances, near_points, _, near_directions, \
        contact_elements, contact_obstacles = near
    own = sphere_self_proximities(T, field.spheres, field.self_collision, self_cutoff,
                                  field.link_count)
    first, second, own_distances, p_first, p_second, own_directions, self_contacts = own
    fixed_links = field.fixed_links
    fixed_rows, fixed_obstacles, fixed_distances, p_fixed, _, fixed_directions = \
        point_obstacle_proximities(T, fixed_links, field.fixed_local, obstacles, cutoff)
    a, b = (near_links.shape[0], first.shape[0]) if field.floating else (0, 0)
    c = extra.links.shape[0]
    f = fixed_rows.shape[0]
    count = a + 2 * b + c + f
    links = np.empty(count, dtype=np.int64)
    points = np.empty((count, 3))
    distances = np.empty(count)
    directions = np.empty((count, 3))
    gains = np.empty(count)
    influences = np.empty(count)
    for k in range(a):
        links[k], distances[k] = near_links[k], near_distances[k]
        gains[k], influences[k] = obstacle_gain[near_obstacles[k]], cutoff[near_obstacles[k]]
        for i in range(3):
            points[k, i], directions[k, i] = near_points[k, i], near_directions[k, i]
    for k in range(b):  # both links of a self-proximity: equal and opposite forces
        for side in range(2):
            row = a + 2 * k + side
            links[row] = first[k] if side == 0 else second[k]
            distances[row], gains[row], influences[row] = own_distances[k], self_gain, \
                self_cutoff
            sign = 1.0 if side == 0 else -1.0
            for i in range(3):
                points[row, i] = p_first[k, i] if side == 0 else p_second[k, i]
                directions[row, i] = sign * own_directions[k, i]
    for k in range(c):
        row = a + 2 * b + k
        links[row], distances[row] = extra.links[k], extra.distances[k]
        gains[row], influences[row] = extra.gains[k], extra.influences[k]
        for i in range(3):
            points[row, i], directions[row, i] = extra.points[k, i], extra.directions[k, i]
    for k in range(f):
        row = a + 2 * b + c + k
        ob = fixed_obstacles[k]
        links[row], distances[row] = fixed_links[fixed_rows[k]], fixed_distances[k]
        gains[row], influences[row] = obstacle_gain[ob], cutoff[ob]
        for i in range(3):
            points[row, i], directions[row, i] = p_fixed[k, i], fixed_directions[k, i]
    rows = RepulsiveRows(links, points, distances, directions, gains, influences)
    tau, U, metric = descent_field(q, T, z, o, field, rows)
    return tau, U, metric, contact_elements, contact_obstacles, self_contacts
