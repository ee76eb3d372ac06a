# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A link's convex hull against a box: a lower bound of their distance from the hull's vertices.

Tighter than cover spheres beside a flat surface, and without FCL: the verification's bounds
(``bounds``) and the search's sphere check (``sphere_distances``) take it for the pairs
their spheres leave near.
"""

import math

import numba
import numpy as np

from .codes import ObstacleKind


@numba.njit(cache=True)
def hull_box_bound(M, e, o, covers, obstacles, b):
    """Raise a pair's bound ``b`` with the element's hull vertices against a box obstacle.

    For a unit direction n, a convex hull is at least min_v n·v - max_x n·x from a box x;
    the directions: the box's axes, and from the box towards the hull's nearest vertex and
    towards the vertices' mean (a surface beside a link is usually one of them). Elements
    without hull vertices and obstacles other than boxes keep ``b``. ``M`` (4, 4) is the
    pose of element e's link, ``covers`` an ``ElementCovers`` bundle and o a column of
    ``obstacles`` (an ``Obstacles`` bundle).
    """
    count = covers.hull_counts[e]
    if count == 0 or obstacles.kinds[o] != ObstacleKind.BOX:
        return b
    R, t, half = obstacles.rotations[o], obstacles.translations[o], obstacles.sizes[o]
    hx, hy, hz = half[0], half[1], half[2]
    start = covers.hull_starts[e]
    local = np.empty((count, 3))  # the vertices in the box's frame
    mx, my, mz = 0.0, 0.0, 0.0
    nearest, best = 0, np.inf
    for i in range(count):
        v = covers.hull_vertices[start + i]
        wx = M[0, 0] * v[0] + M[0, 1] * v[1] + M[0, 2] * v[2] + M[0, 3] - t[0]
        wy = M[1, 0] * v[0] + M[1, 1] * v[1] + M[1, 2] * v[2] + M[1, 3] - t[1]
        wz = M[2, 0] * v[0] + M[2, 1] * v[1] + M[2, 2] * v[2] + M[2, 3] - t[2]
        x = R[0, 0] * wx + R[1, 0] * wy + R[2, 0] * wz
        y = R[0, 1] * wx + R[1, 1] * wy + R[2, 1] * wz
        z = R[0, 2] * wx + R[1, 2] * wy + R[2, 2] * wz
        local[i, 0], local[i, 1], local[i, 2] = x, y, z
        mx, my, mz = mx + x, my + y, mz + z
        gap = max(abs(x) - hx, 0.0) ** 2 + max(abs(y) - hy, 0.0) ** 2 + \
            max(abs(z) - hz, 0.0) ** 2
        if gap < best:
            nearest, best = i, gap
    mx, my, mz = mx / count, my / count, mz / count
    for direction in range(5):
        if direction < 3:
            nx, ny, nz = 0.0, 0.0, 0.0
            if direction == 0:
                nx = 1.0 if mx >= 0.0 else -1.0
            elif direction == 1:
                ny = 1.0 if my >= 0.0 else -1.0
            else:
                nz = 1.0 if mz >= 0.0 else -1.0
        else:
            px, py, pz = (local[nearest, 0], local[nearest, 1], local[nearest, 2]) \
                if direction == 3 else (mx, my, mz)
            nx = px - min(max(px, -hx), hx)
            ny = py - min(max(py, -hy), hy)
            nz = pz - min(max(pz, -hz), hz)
            norm = math.sqrt(nx * nx + ny * ny + nz * nz)
            if norm == 0.0:
                continue
            nx, ny, nz = nx / norm, ny / norm, nz / norm
        low = np.inf
        for i in range(count):
            low = min(low, nx * local[i, 0] + ny * local[i, 1] + nz * local[i, 2])
        b = max(b, low - abs(nx) * hx - abs(ny) * hy - abs(nz) * hz)
    return b
