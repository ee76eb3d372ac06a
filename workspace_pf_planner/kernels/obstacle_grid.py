# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A uniform grid over the obstacles' world-axes boxes: the obstacles near a point.

A point cloud gives thousands of small boxes; a robot element is near a few dozen of them.
The verification's batched bounds and the search's sphere check ask, per element and pose,
which obstacles can be within a reach; the grid answers with every obstacle whose box (its
shape's, within its bounding sphere's) comes within the reach, a superset of those whose
shape does, so that the far ones cost nothing. The answers are the same as looking at every
obstacle that way. Boxes, not bounding spheres: a cloud's slabs are long and thin.
"""

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def build_obstacle_grid(lows, highs, radii, cell, large_radius):
    """Return the ``ObstacleGrid`` fields (origin, shape, starts, members, large).

    Each obstacle (bounding box ``lows``, ``highs`` (O, 3)) is listed in every cell its box
    overlaps, or apart when its bounding radius is over ``large_radius``.
    """
    count = lows.shape[0]
    small = np.zeros(count, dtype=np.bool_)
    low = np.full(3, np.inf)
    high = np.full(3, -np.inf)
    for o in range(count):
        if radii[o] <= large_radius:
            small[o] = True
            for r in range(3):
                low[r] = min(low[r], lows[o, r])
                high[r] = max(high[r], highs[o, r])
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
            i0, i1 = _cell_range(lows[o, 0], highs[o, 0], low[0], cell, shape[0])
            j0, j1 = _cell_range(lows[o, 1], highs[o, 1], low[1], cell, shape[1])
            k0, k1 = _cell_range(lows[o, 2], highs[o, 2], low[2], cell, shape[2])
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


@numba.njit(cache=True, inline='always')
def _box_gap_squared(lows, highs, o, x, y, z):
    """Squared distance of point (x, y, z) to obstacle o's bounding box (0 inside)."""
    dx = max(lows[o, 0] - x, 0.0, x - highs[o, 0])
    dy = max(lows[o, 1] - y, 0.0, y - highs[o, 1])
    dz = max(lows[o, 2] - z, 0.0, z - highs[o, 2])
    return dx * dx + dy * dy + dz * dz


@numba.njit(cache=True)
def grid_candidates(grid, x, y, z, reach, stamp, mark, out):
    """Write to ``out`` the obstacles that may come within ``reach``; return their count.

    Every obstacle whose bounding box comes within ``reach`` of (x, y, z) is listed, once,
    and so every obstacle whose shape does (its box holds it). ``stamp`` (O,) int64
    remembers the last query that looked at each obstacle: ``mark`` must differ from every
    earlier query's of the same ``stamp``.
    """
    count = 0
    lows, highs = grid.lows, grid.highs
    squared = reach * reach
    for b in range(grid.large.shape[0]):
        o = grid.large[b]
        if stamp[o] != mark:
            stamp[o] = mark
            if _box_gap_squared(lows, highs, o, x, y, z) <= squared:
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
        gx = max(origin[0] + i * cell - x, 0.0, x - origin[0] - (i + 1) * cell)
        for j in range(j0, j1 + 1):
            gy = max(origin[1] + j * cell - y, 0.0, y - origin[1] - (j + 1) * cell)
            for k in range(k0, k1 + 1):
                gz = max(origin[2] + k * cell - z, 0.0, z - origin[2] - (k + 1) * cell)
                if gx * gx + gy * gy + gz * gz > squared:
                    continue  # the cell's corner beyond the reach: its members are too
                c = (i * shape[1] + j) * shape[2] + k
                for m in range(grid.starts[c], grid.starts[c + 1]):
                    o = grid.members[m]
                    if stamp[o] != mark:
                        stamp[o] = mark
                        if _box_gap_squared(lows, highs, o, x, y, z) <= squared:
                            out[count] = o
                            count += 1
    return count
