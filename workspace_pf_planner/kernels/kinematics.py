# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Compiled forward kinematics and linear-velocity Jacobians of points on links."""

import math

import numba
import numpy as np

from .codes import JointKind


@numba.njit(cache=True, nogil=True)
def forward_kinematics(Q, kinematics):
    """Link poses (K, L, 4, 4), world joint axes and origins (K, V, 3) at Q (K, n).

    ``kinematics``: a ``Kinematics`` bundle. Variables are ``A q + b`` (held and mimic
    joints included).
    """
    A, b = kinematics.A, kinematics.b
    joint_parent, joint_child = kinematics.joint_parent, kinematics.joint_child
    joint_variable, joint_kind = kinematics.joint_variable, kinematics.joint_kind
    joint_origin = kinematics.joint_origin
    axis_links, axis_local = kinematics.axis_links, kinematics.axis_local
    K, n = Q.shape
    V = A.shape[0]
    L = joint_child.shape[0] + 1
    T = np.empty((K, L, 4, 4))
    z = np.empty((K, axis_links.shape[0], 3))
    o = np.empty((K, axis_links.shape[0], 3))
    values = np.empty(V)
    M = np.empty((4, 4))
    for k in range(K):
        for v in range(V):
            s = b[v]
            for i in range(n):
                s += A[v, i] * Q[k, i]
            values[v] = s
        for r in range(4):
            for col in range(4):
                T[k, 0, r, col] = 1.0 if r == col else 0.0
        for j in range(joint_child.shape[0]):
            for r in range(4):
                for col in range(4):
                    M[r, col] = joint_origin[j, r, col]
            if joint_kind[j] == JointKind.REVOLUTE:
                c, s = math.cos(values[joint_variable[j]]), math.sin(values[joint_variable[j]])
                for r in range(3):
                    for col in range(3):
                        M[r, col] = kinematics.rotation_constant[j, r, col] + \
                            c * kinematics.rotation_cosine[j, r, col] + \
                            s * kinematics.rotation_sine[j, r, col]
            elif joint_kind[j] == JointKind.PRISMATIC:
                for r in range(3):
                    M[r, 3] += values[joint_variable[j]] * kinematics.prismatic_direction[j, r]
            P = T[k, joint_parent[j]]
            C = T[k, joint_child[j]]
            for r in range(3):
                for col in range(4):
                    C[r, col] = P[r, 0] * M[0, col] + P[r, 1] * M[1, col] + \
                        P[r, 2] * M[2, col] + P[r, 3] * M[3, col]
            C[3, 0], C[3, 1], C[3, 2], C[3, 3] = 0.0, 0.0, 0.0, 1.0
        # The joint axis is fixed in the child frame; the joint origin is the child origin
        # (less the prismatic travel).
        for a in range(axis_links.shape[0]):
            C = T[k, axis_links[a]]
            for r in range(3):
                z[k, a, r] = C[r, 0] * axis_local[a, 0] + C[r, 1] * axis_local[a, 1] + \
                    C[r, 2] * axis_local[a, 2]
            travel = values[kinematics.axis_variable[a]] * kinematics.axis_prismatic[a]
            for r in range(3):
                o[k, a, r] = C[r, 3] - z[k, a, r] * travel
    return T, z, o


@numba.njit(cache=True)
def world_points(T, links, local):
    """World positions (S, 3) of points ``local`` (S, 3) fixed in links ``links``."""
    out = np.empty((links.shape[0], 3))
    for s in range(links.shape[0]):
        F = T[links[s]]
        for r in range(3):
            out[s, r] = F[r, 0] * local[s, 0] + F[r, 1] * local[s, 1] + \
                F[r, 2] * local[s, 2] + F[r, 3]
    return out


@numba.njit(cache=True)
def variable_jacobian(J, z, o, moves, revolute, point):
    """Fill J (3, V): a point's linear-velocity Jacobian over the joint variables.

    Column v is ``z_v x (p - o_v)`` (revolute) or ``z_v`` (prismatic) where variable v moves
    the point's link (``moves``, that link's row), else zero.
    """
    for v in range(z.shape[0]):
        if not moves[v]:
            J[0, v], J[1, v], J[2, v] = 0.0, 0.0, 0.0
        elif revolute[v]:
            rx, ry, rz = point[0] - o[v, 0], point[1] - o[v, 1], point[2] - o[v, 2]
            J[0, v] = z[v, 1] * rz - z[v, 2] * ry
            J[1, v] = z[v, 2] * rx - z[v, 0] * rz
            J[2, v] = z[v, 0] * ry - z[v, 1] * rx
        else:
            J[0, v], J[1, v], J[2, v] = z[v, 0], z[v, 1], z[v, 2]


@numba.njit(cache=True, nogil=True)
def point_jacobians(z, o, jacobians, links, points):
    """Jacobians (P, 3, n) of world points on links ``links``: the variable Jacobian @ A.

    ``z``, ``o``: world joint axes and origins (V, 3); ``jacobians``: a ``Jacobians``
    bundle; ``points`` (P, 3): the points in the world frame.
    """
    A = jacobians.A
    J = np.empty((3, z.shape[0]))
    out = np.zeros((links.shape[0], 3, A.shape[1]))
    for p in range(links.shape[0]):
        variable_jacobian(J, z, o, jacobians.moves[links[p]], jacobians.revolute, points[p])
        for r in range(3):
            for v in range(z.shape[0]):
                if J[r, v] != 0.0:
                    for i in range(A.shape[1]):
                        out[p, r, i] += J[r, v] * A[v, i]
    return out
