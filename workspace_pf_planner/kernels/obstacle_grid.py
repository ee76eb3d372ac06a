# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A uniform grid over the obstacles' bounding spheres: the obstacles near a point.

A point cloud gives thousands of small boxes; a robot element is near a few dozen of them.
The verification's batched bounds and the search's sphere check ask, per element and pose,
which obstacles can be within a reach; the grid answers with a superset (every obstacle
whose bounding sphere comes within the reach, and a few more), so that the far ones cost
nothing. The answers are the same as looking at every obstacle.
"""

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def build_obstacle_grid(centres, radii, cell, large_radius):
    """Return the ``ObstacleGrid`` fields (origin, shape, starts, members, large)."""
    count = centres.shape[0]
    small = np.zeros(count, dtype=np.bool_)
    low = np.full(3, np.inf)
    high = np.full(3, -np.inf)
    for o in range(count):
        if radii[o] <= large_radius:
            small[o] = True
            for r in range(3):
                low[r] = min(low[r], centres[o, r] - radii[o])
                high[r] = max(high[r], centres[o, r] + radii[o])
    if not small.any():
        low[:] = 0.0
        high[:] = cell
    shape = np.empty(3, dtype=np.int64)
    for r in range(3):
        shape[r] = max(1, int(math.ceil((high[r] - low[r]) / cell)))
    cells = shape[0] * shape[1] * shape[2]
    counts = np.zeros(cells + 1, dtype=np.int64)
    for sweep in range(2):  # count the members of each cell, then place them
        if sweep == 1:
            for c in range(cells):
                counts[c + 1] += counts[c]
            members = np.empty(counts[cells], dtype=np.int64)
            filled = counts[:cells].copy()
        for o in range(count):
            if not small[o]:
                continue
            i0, i1 = _cell_range(centres[o, 0] - radii[o], centres[o, 0] + radii[o], low[0],
                                 cell, shape[0])
            j0, j1 = _cell_range(centres[o, 1] - radii[o], centres[o, 1] + radii[o], low[1],
                                 cell, shape[1])
            k0, k1 = _cell_range(centres[o, 2] - radii[o], centres[o, 2] + radii[o], low[2],
                                 cell, shape[2])
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    for k in range(k0, k1 + 1):
                        c = (i * shape[1] + j) * shape[2] + k
                        if sweep == 0:
                            counts[c + 1] += 1
                        else:
                            members[filled[c]] = o
                            filled[c] += 1
    large = np.flatnonzero(~small).astype(np.int64)
    return low, shape, counts, members, large


@numba.njit(cache=True)
def _cell_range(lower, upper, origin, cell, cells):
    """The first and last cell index along one axis that [lower, upper] overlaps (clamped)."""
    first = int(math.floor((lower - origin) / cell))
    last = int(math.floor((upper - origin) / cell))
    return max(first, 0), min(last, cells - 1)


@numba.njit(cache=True)
def grid_candidates(grid, x, y, z, reach, stamp, mark, out):
    """Write to ``out`` the obstacles that may come within ``reach``; return their count.

    Every obstacle whose bounding sphere comes within ``reach`` of (x, y, z) is listed,
    once, with perhaps a few farther ones. ``stamp`` (O,) int64 remembers the last query
    that listed each obstacle: ``mark`` must differ from every earlier query's of the same
    ``stamp``.
    """
    count = 0
    for b in range(grid.large.shape[0]):
        o = grid.large[b]
        if stamp[o] != mark:
            stamp[o] = mark
            out[count] = o
            count += 1
    shape, origin, cell = grid.shape, grid.origin, grid.cell
    if x + reach < origin[0] or y + reach < origin[1] or z + reach < origin[2] or \
            x - reach > origin[0] + shape[0] * cell or \
            y - reach > origin[1] + shape[1] * cell or \
            z - reach > origin[2] + shape[2] * cell:
        return count
    i0, i1 = _cell_range(x - reach, x + reach, origin[0], cell, shape[0])
    j0, j1 = _cell_range(y - reach, y + reach, origin[1], cell, shape[1])
    k0, k1 = _cell_range(z - reach, z + reach, origin[2], cell, shape[2])
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            for k in range(k0, k1 + 1):
                c = (i * shape[1] + j) * shape[2] + k
                for m in range(grid.starts[c], grid.starts[c + 1]):
                    o = grid.members[m]
                    if stamp[o] != mark:
                        stamp[o] = mark
                        out[count] = o
                        count += 1
    return count
