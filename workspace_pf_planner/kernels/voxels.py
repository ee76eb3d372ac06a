# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The compiled voxel hash of a point cloud: which cells of a dense grid hold points.

One pass over the points, straight from a PointCloud2's bytes (x, y, z may be strided views
of its records): transform into the planning frame, skip non-finite points and points
outside the grid, and collect each cell the first time a point marks it. As numpy passes,
the dozen temporaries of 300k points would cost more than the whole loop.
"""

import numba


@numba.njit(cache=True, nogil=True)
def occupy_cells(x, y, z, R, t, origin, inverse_size, shape, occupancy, found):
    """Write the flat indices of the cells holding points into ``found``; return how many.

    Args:
        x: (N,) float32 or float64 x coordinates in the cloud's frame (any strides).
        y: (N,) y coordinates.
        z: (N,) z coordinates.
        R: (3, 3) rotation of the cloud's frame in the grid's.
        t: (3,) translation of the cloud's frame in the grid's [m].
        origin: (3,) the grid's lower corner [m].
        inverse_size: 1 / voxel size [1/m].
        shape: (3,) int64 cells along x, y, z.
        occupancy: (C,) bool scratch over the grid's cells, all False; left all False.
        found: (>= min(N, C),) int64 receiving the occupied cells, in the order first seen.
    """
    nx, ny, nz = shape[0], shape[1], shape[2]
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
        cell = (int(fx) * ny + int(fy)) * nz + int(fz)
        if not occupancy[cell]:
            occupancy[cell] = True
            found[count] = cell
            count += 1
    for k in range(count):
        occupancy[found[k]] = False
    return count


@numba.njit(cache=True, nogil=True)
def cells_on_robot(centres, bounds, bound_radii, covers, cover_radii, cover_inner,
                   cover_starts, cover_counts, planes, plane_starts, plane_counts, reach,
                   on_robot):
    """Mark the points within ``reach`` of a robot element, screened coarse to fine.

    A point within ``reach`` of a sphere inside an element's hull is on it at once; the
    hull's planes decide for the points the cover spheres hold and no inner sphere does.

    Args:
        centres: (K, 3) points in the world frame [m].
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
        reach: [m] how far from an element a point counts as on it.
        on_robot: (K,) bool receiving the marks.
    """
    for k in range(centres.shape[0]):
        x, y, z = centres[k, 0], centres[k, 1], centres[k, 2]
        on_robot[k] = False
        for e in range(bounds.shape[0]):
            dx, dy, dz = x - bounds[e, 0], y - bounds[e, 1], z - bounds[e, 2]
            limit = bound_radii[e] + reach
            if dx * dx + dy * dy + dz * dz > limit * limit:
                continue
            covered = False
            inside = False
            for s in range(cover_starts[e], cover_starts[e] + cover_counts[e]):
                dx, dy, dz = x - covers[s, 0], y - covers[s, 1], z - covers[s, 2]
                squared = dx * dx + dy * dy + dz * dz
                inner = cover_inner[s] + reach
                if cover_inner[s] > 0.0 and squared <= inner * inner:
                    inside = True
                    break
                limit = cover_radii[s] + reach
                if squared <= limit * limit:
                    covered = True
            if not (covered or inside):
                continue
            if not inside:
                inside = True
                for f in range(plane_starts[e], plane_starts[e] + plane_counts[e]):
                    if planes[f, 0] * x + planes[f, 1] * y + planes[f, 2] * z + \
                            planes[f, 3] > reach:
                        inside = False
                        break
            if inside:
                on_robot[k] = True
                break
