# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The compiled voxel hash of a point cloud: which cells of a dense grid hold points.

One pass over the points, straight from a PointCloud2's bytes (x, y, z may be strided views
of its records): transform into the planning frame, skip non-finite points and points
outside the grid, and collect each cell the first time a point marks it. As numpy passes,
the dozen temporaries of 300k points would cost more than the whole loop.
"""

import math

import numba
import numpy as np


# Each cell's points are bounded to a tenth of the cell along each axis: per axis, a two-bit
# count (to three) of the points in each slice of the cell, the three axes' counts one
# 64-bit word per occupied cell.
SLICES = 10
_FULL = np.uint64(3)


@numba.njit(cache=True, nogil=True)
def occupy_cells_bounded(x, y, z, R, t, origin, inverse_size, shape, slots, found, words,
                         first, last, trim):
    """Collect the cells holding points, and the slices of each cell its points fall in.

    ``found`` receives the occupied cells' flat indices in the order first seen; the return
    value is how many. A cell is cut in ``SLICES`` slices along each axis; bits
    ``2 (a SLICES + s)`` and the next of its word count the points in slice s along axis a,
    up to three. The grid holds only each occupied cell's place in the list (four bytes a
    cell, as much of it in the caches as can be); the words of the few thousand occupied
    cells stay in them.

    Args:
        x: (N,) float32 or float64 x coordinates in the cloud's frame (any strides).
        y: (N,) y coordinates.
        z: (N,) z coordinates.
        R: (3, 3) rotation of the cloud's frame in the grid's.
        t: (3,) translation of the cloud's frame in the grid's [m].
        origin: (3,) the grid's lower corner [m].
        inverse_size: 1 / voxel size [1/m].
        shape: (3,) int64 cells along x, y, z.
        slots: (C,) uint32 scratch over the grid's cells, all 0; left all 0.
        found: (>= min(N, C),) int64 receiving the occupied cells, in the order first seen.
        words: (>= min(N, C),) uint64 scratch: the found cells' counts.
        first: (>= min(N, C), 3) uint8 receiving each found cell's first slice per axis.
        last: (>= min(N, C), 3) uint8 receiving its last slice per axis.
        trim: whether an end slice of one or two points next to a slice of three or more
            is left out: a noise tail, within a slice of the rest (the caller's margin must
            cover a slice).
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
    top = SLICES - 1
    count = 0
    for i in range(x.shape[0]):
        px, py, pz = float(x[i]), float(y[i]), float(z[i])
        wx = R[0, 0] * px + R[0, 1] * py + R[0, 2] * pz + t[0]
        wy = R[1, 0] * px + R[1, 1] * py + R[1, 2] * pz + t[1]
        wz = R[2, 0] * px + R[2, 1] * py + R[2, 2] * pz + t[2]
        fx = (wx - origin[0]) * inverse_size
        fy = (wy - origin[1]) * inverse_size
        fz = (wz - origin[2]) * inverse_size
        # Written so that NaNs fail every comparison and are skipped.
        if not (fx >= 0.0 and fx < nx and fy >= 0.0 and fy < ny and fz >= 0.0 and fz < nz):
            continue
        ix, iy, iz = int(fx), int(fy), int(fz)
        cell = (ix * ny + iy) * nz + iz
        # The products can round up to SLICES just below a cell's upper face.
        sx = min(int((fx - ix) * SLICES), top)
        sy = min(int((fy - iy) * SLICES), top)
        sz = min(int((fz - iz) * SLICES), top)
        slot = slots[cell]
        if slot == 0:
            found[count] = cell
            words[count] = 0
            count += 1
            slot = count
            slots[cell] = slot
        word = words[slot - 1]
        # Each slice's count grows to three and stays (branch-free: one word in a register).
        shift = np.uint64(2 * sx)
        word += np.uint64((word >> shift) & _FULL != _FULL) << shift
        shift = np.uint64(2 * (SLICES + sy))
        word += np.uint64((word >> shift) & _FULL != _FULL) << shift
        shift = np.uint64(2 * (2 * SLICES + sz))
        word += np.uint64((word >> shift) & _FULL != _FULL) << shift
        words[slot - 1] = word
    for k in range(count):
        word = words[k]
        for a in range(3):
            low, high = -1, -1
            for s in range(SLICES):
                if (word >> np.uint64(2 * (a * SLICES + s))) & _FULL:
                    if low < 0:
                        low = s
                    high = s
            if trim and low < high:
                base = 2 * a * SLICES
                if (word >> np.uint64(base + 2 * low)) & _FULL != _FULL and \
                        (word >> np.uint64(base + 2 * low + 2)) & _FULL == _FULL:
                    low += 1
                if (word >> np.uint64(base + 2 * high)) & _FULL != _FULL and \
                        (word >> np.uint64(base + 2 * high - 2)) & _FULL == _FULL:
                    high -= 1
            first[k, a], last[k, a] = low, high
        slots[found[k]] = 0
    return count


@numba.njit(cache=True, nogil=True)
def cells_on_robot(centres, half, bounds, bound_radii, covers, cover_radii, cover_inner,
                   cover_starts, cover_counts, planes, plane_starts, plane_counts, reach,
                   on_robot):
    """Mark the boxes that reach within ``reach`` of a robot element, screened coarse to fine.

    A box within ``reach`` of a sphere inside an element's hull is on it at once; the hull's
    planes decide for the boxes the cover spheres hold and no inner sphere does.

    Args:
        centres: (K, 3) box centres in the world frame [m].
        half: (K, 3) their half extents along the world axes (0: points) [m].
        bounds: (E, 3) the elements' bounding-sphere centres [m].
        bound_radii: (E,) their radii [m].
        covers: (S, 3) the elements' cover-sphere centres, element by element [m].
        cover_radii: (S,) their radii [m].
        cover_inner: (S,) radii of spheres about the same centres inside the element's hull
            (0: none) [m].
        cover_starts: (E,) each element's first cover sphere.
        cover_counts: (E,) its number of cover spheres.
        planes: (F, 4) hull face planes (n, -n·p) in the world frame, element by element.
        plane_starts: (E,) each element's first plane.
        plane_counts: (E,) its number of planes (0: the cover spheres decide).
        reach: [m] how far from an element a box counts as on it.
        on_robot: (K,) bool receiving the marks.
    """
    for k in range(centres.shape[0]):
        x, y, z = centres[k, 0], centres[k, 1], centres[k, 2]
        hx, hy, hz = half[k, 0], half[k, 1], half[k, 2]
        # The spheres are screened with the box's circumscribed sphere.
        spread = math.sqrt(hx * hx + hy * hy + hz * hz) + reach
        on_robot[k] = False
        for e in range(bounds.shape[0]):
            dx, dy, dz = x - bounds[e, 0], y - bounds[e, 1], z - bounds[e, 2]
            limit = bound_radii[e] + spread
            if dx * dx + dy * dy + dz * dz > limit * limit:
                continue
            covered = False
            inside = False
            for s in range(cover_starts[e], cover_starts[e] + cover_counts[e]):
                dx, dy, dz = x - covers[s, 0], y - covers[s, 1], z - covers[s, 2]
                squared = dx * dx + dy * dy + dz * dz
                inner = cover_inner[s] + spread
                if cover_inner[s] > 0.0 and squared <= inner * inner:
                    inside = True
                    break
                limit = cover_radii[s] + spread
                if squared <= limit * limit:
                    covered = True
            if not (covered or inside):
                continue
            if not inside:
                inside = True
                for f in range(plane_starts[e], plane_starts[e] + plane_counts[e]):
                    # The box's corner deepest behind the plane.
                    nearest = planes[f, 0] * x + planes[f, 1] * y + planes[f, 2] * z + \
                        planes[f, 3] - abs(planes[f, 0]) * hx - abs(planes[f, 1]) * hy - \
                        abs(planes[f, 2]) * hz
                    if nearest > reach:
                        inside = False
                        break
            if inside:
                on_robot[k] = True
                break


@numba.njit(cache=True, nogil=True)
def merge_along(line, position, low, high, inner_low, inner_high, axis, tolerance, group):
    """Merge boxes that follow each other along ``axis`` and nearly agree across it.

    Rows are sorted by line, then by position (a cell index along ``axis``). A row joins a
    group of its line that ended at the position before it when the group's box, grown to
    hold the row, reaches at most ``tolerance`` past the inner box (the intersection of the
    members' extents) across ``axis``, and the row begins at most ``tolerance`` past the
    group's end along it. Each group takes at most one row per position.

    Args:
        line: (R,) int64 the rows' lines (rows of different lines never merge).
        position: (R,) int64 their cell index along ``axis``.
        low: (R, 3) float64 the rows' boxes' lower corners.
        high: (R, 3) their upper corners.
        inner_low: (R, 3) the lower corners of their members' intersections.
        inner_high: (R, 3) its upper corners.
        axis: 0, 1 or 2.
        tolerance: how far a box may reach past its inner box across ``axis``.
        group: (R,) int64 receiving each row's group.

    Returns:
        The groups' boxes, inner boxes (lower, upper corners (G, 3) each) and first rows.
    """
    rows = line.shape[0]
    g_low = np.empty((rows, 3))
    g_high = np.empty((rows, 3))
    g_inner_low = np.empty((rows, 3))
    g_inner_high = np.empty((rows, 3))
    g_first = np.empty(rows, dtype=np.int64)
    taken = np.full(rows, -1, dtype=np.int64)  # the position a group last took a row at
    previous = np.empty(rows, dtype=np.int64)  # the groups that took a row at position - 1
    current = np.empty(rows, dtype=np.int64)
    previous_count = 0
    current_count = 0
    count = 0
    for r in range(rows):
        if r == 0 or line[r] != line[r - 1] or position[r] != position[r - 1]:
            if r > 0 and line[r] == line[r - 1] and position[r] == position[r - 1] + 1:
                previous[:current_count] = current[:current_count]
                previous_count = current_count
            else:
                previous_count = 0
            current_count = 0
        chosen = -1
        for c in range(previous_count):
            g = previous[c]
            if taken[g] == position[r] or low[r, axis] - g_high[g, axis] > tolerance:
                continue
            fits = True
            for b in range(3):
                if b == axis:
                    continue
                u_low = min(g_low[g, b], low[r, b])
                u_high = max(g_high[g, b], high[r, b])
                if max(g_inner_low[g, b], inner_low[r, b]) - u_low > tolerance or \
                        u_high - min(g_inner_high[g, b], inner_high[r, b]) > tolerance:
                    fits = False
                    break
            if fits:
                chosen = g
                break
        if chosen < 0:
            chosen = count
            count += 1
            g_low[chosen] = low[r]
            g_high[chosen] = high[r]
            g_inner_low[chosen] = inner_low[r]
            g_inner_high[chosen] = inner_high[r]
            g_first[chosen] = r
        else:
            for b in range(3):
                g_low[chosen, b] = min(g_low[chosen, b], low[r, b])
                g_high[chosen, b] = max(g_high[chosen, b], high[r, b])
                if b != axis:
                    g_inner_low[chosen, b] = max(g_inner_low[chosen, b], inner_low[r, b])
                    g_inner_high[chosen, b] = min(g_inner_high[chosen, b], inner_high[r, b])
        taken[chosen] = position[r]
        current[current_count] = chosen
        current_count += 1
        group[r] = chosen
    # Along the axis a group is one piece from here on: its inner box spans it.
    for g in range(count):
        g_inner_low[g, axis] = g_low[g, axis]
        g_inner_high[g, axis] = g_high[g, axis]
    return (g_low[:count], g_high[:count], g_inner_low[:count], g_inner_high[:count],
            g_first[:count])
