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
        found: (>= C or N,) int64 receiving the occupied cells, in the order first seen.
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
