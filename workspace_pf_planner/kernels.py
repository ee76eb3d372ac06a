# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Compiled inner loops: forward kinematics and the descent's sphere distances.

One descent iteration needs the link poses and the distances of a few hundred fitted spheres
(``geometry.fitted_spheres``) to the obstacles and to each other. In numpy each of these is a
chain of calls on arrays of a few dozen elements, where the per-call cost, not the
arithmetic, sets the time (a numpy iteration measured ~0.6 ms, ten times its FCL queries).
Here they are plain loops compiled by numba (``cache=True``: compiled once per install and
loaded from ``__pycache__`` afterwards). Callers pass arrays; the meaning of every array is
documented where it is built (``RobotModel._prepare_kinematics``,
``RobotGeometry._build_fitted_spheres``, ``CollisionWorld._analytic_obstacles``).
"""

import math

import numba
import numpy as np

from . import potentials

# Joint kinds (robot_model's numbering).
JOINT_FIXED, JOINT_REVOLUTE, JOINT_PRISMATIC = 0, 1, 2
# Analytic obstacle kinds of the sphere kernels.
BOX, CYLINDER, SPHERE = 0, 1, 2


@numba.njit(cache=True, nogil=True)
def forward_kinematics(Q, A, b, joint_parent, joint_child, joint_variable, joint_kind,
                       joint_origin, rotation_constant, rotation_cosine, rotation_sine,
                       prismatic_direction, axis_links, axis_local, axis_variable,
                       axis_prismatic):
    """Link poses (K, L, 4, 4), world joint axes and origins (K, V, 3) at Q (K, n).

    Joints are in depth-first order (parents first). A revolute joint's rotation is
    ``constant + cos(a) cosine + sin(a) sine`` (Rodrigues' formula premultiplied by the
    joint origin); a prismatic joint adds ``value * direction`` to its origin's translation.
    Variables are ``A q + b`` (held and mimic joints included).
    """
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
            if joint_kind[j] == JOINT_REVOLUTE:
                c, s = math.cos(values[joint_variable[j]]), math.sin(values[joint_variable[j]])
                for r in range(3):
                    for col in range(3):
                        M[r, col] = rotation_constant[j, r, col] + \
                            c * rotation_cosine[j, r, col] + s * rotation_sine[j, r, col]
            elif joint_kind[j] == JOINT_PRISMATIC:
                for r in range(3):
                    M[r, 3] += values[joint_variable[j]] * prismatic_direction[j, r]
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
            travel = values[axis_variable[a]] * axis_prismatic[a]
            for r in range(3):
                o[k, a, r] = C[r, 3] - z[k, a, r] * travel
    return T, z, o


@numba.njit(cache=True)
def _world_points(T, links, local):
    """World positions (S, 3) of points ``local`` (S, 3) fixed in links ``links``."""
    out = np.empty((links.shape[0], 3))
    for s in range(links.shape[0]):
        F = T[links[s]]
        for r in range(3):
            out[s, r] = F[r, 0] * local[s, 0] + F[r, 1] * local[s, 1] + \
                F[r, 2] * local[s, 2] + F[r, 3]
    return out


@numba.njit(cache=True)
def _gap(a, radius_a, b, radius_b):
    """Distance between spheres centred at a and b (3,): negative where they overlap."""
    return math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2) - \
        radius_a - radius_b


@numba.njit(cache=True)
def _obstacle_distance(kind, R, t, size, x, y, z):
    """Signed distance of point (x, y, z) to an analytic obstacle (pose R, t).

    ``size``: half extents (box), (radius, half length, 0) (cylinder about its z axis),
    (radius, 0, 0) (sphere).
    """
    dx, dy, dz = x - t[0], y - t[1], z - t[2]
    if kind == SPHERE:
        return math.sqrt(dx * dx + dy * dy + dz * dz) - size[0]
    lx = R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz
    ly = R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz
    lz = R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz
    if kind == BOX:
        qx, qy, qz = abs(lx) - size[0], abs(ly) - size[1], abs(lz) - size[2]
        outside = math.sqrt(max(qx, 0.0) ** 2 + max(qy, 0.0) ** 2 + max(qz, 0.0) ** 2)
        return outside + min(max(qx, max(qy, qz)), 0.0)
    radial = math.sqrt(lx * lx + ly * ly) - size[0]
    axial = abs(lz) - size[1]
    outside = math.sqrt(max(radial, 0.0) ** 2 + max(axial, 0.0) ** 2)
    return outside + min(max(radial, axial), 0.0)


@numba.njit(cache=True)
def _obstacle_surface(kind, R, t, size, point, surface, normal):
    """Write the nearest surface point of an analytic obstacle to ``point``, and ∇ρ there.

    ∇ρ (unit) points from the surface toward the point; inside, it is the outward normal of
    the nearest face. ``surface`` and ``normal`` (3,) receive them.
    """
    dx, dy, dz = point[0] - t[0], point[1] - t[1], point[2] - t[2]
    if kind == SPHERE:
        norm = math.sqrt(dx * dx + dy * dy + dz * dz)
        nx, ny, nz = (dx / norm, dy / norm, dz / norm) if norm > 1e-12 else (0.0, 0.0, 1.0)
        surface[0], surface[1], surface[2] = (t[0] + size[0] * nx, t[1] + size[0] * ny,
                                              t[2] + size[0] * nz)
        normal[0], normal[1], normal[2] = nx, ny, nz
        return
    lx = R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz
    ly = R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz
    lz = R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz
    sx, sy, sz = lx, ly, lz  # the nearest surface point, in the obstacle frame
    ox, oy, oz = 0.0, 0.0, 0.0  # ∇ρ in the obstacle frame, when inside
    if kind == BOX:
        inside = abs(lx) <= size[0] and abs(ly) <= size[1] and abs(lz) <= size[2]
        if inside:  # out through the face of least depth
            gx, gy, gz = size[0] - abs(lx), size[1] - abs(ly), size[2] - abs(lz)
            if gx <= gy and gx <= gz:
                ox = 1.0 if lx >= 0.0 else -1.0
                sx = ox * size[0]
            elif gy <= gz:
                oy = 1.0 if ly >= 0.0 else -1.0
                sy = oy * size[1]
            else:
                oz = 1.0 if lz >= 0.0 else -1.0
                sz = oz * size[2]
        else:
            sx = min(max(lx, -size[0]), size[0])
            sy = min(max(ly, -size[1]), size[1])
            sz = min(max(lz, -size[2]), size[2])
    else:  # cylinder about its z axis
        radial = math.sqrt(lx * lx + ly * ly)
        inside = radial <= size[0] and abs(lz) <= size[1]
        if inside:
            if size[0] - radial < size[1] - abs(lz) and radial > 1e-12:
                ox, oy = lx / radial, ly / radial
                sx, sy = ox * size[0], oy * size[0]
            else:
                oz = 1.0 if lz >= 0.0 else -1.0
                sz = oz * size[1]
        else:
            if radial > size[0]:
                sx, sy = lx * size[0] / radial, ly * size[0] / radial
            sz = min(max(lz, -size[1]), size[1])
    if not inside:
        ox, oy, oz = lx - sx, ly - sy, lz - sz
        norm = math.sqrt(ox * ox + oy * oy + oz * oz)
        ox, oy, oz = (ox / norm, oy / norm, oz / norm) if norm > 1e-12 else (0.0, 0.0, 1.0)
    for i in range(3):
        surface[i] = R[i, 0] * sx + R[i, 1] * sy + R[i, 2] * sz + t[i]
        normal[i] = R[i, 0] * ox + R[i, 1] * oy + R[i, 2] * oz


@numba.njit(cache=True)
def _nearest_to_obstacle(world, radii, start, count, kind, R, t, size, enough):
    """The smallest signed distance of spheres start..start+count to an obstacle, and which.

    Stops at the first sphere at most ``enough`` away (-inf: never).
    """
    nearest, which = np.inf, -1
    for s in range(start, start + count):
        d = _obstacle_distance(kind, R, t, size, world[s, 0], world[s, 1], world[s, 2]) - \
            radii[s]
        if d < nearest:
            nearest, which = d, s
            if d <= enough:
                break
    return nearest, which


@numba.njit(cache=True)
def _proximity_rows(kept):
    """Result rows, uninitialized, for the pairs whose entry in ``kept`` is >= 0.

    Link and other indices, distances, points on the link and on the other, directions.
    """
    count = 0
    for row in range(kept.shape[0]):
        for column in range(kept.shape[1]):
            if kept[row, column] >= 0:
                count += 1
    return (np.empty(count, dtype=np.int64), np.empty(count, dtype=np.int64), np.empty(count),
            np.empty((count, 3)), np.empty((count, 3)), np.empty((count, 3)))


@numba.njit(cache=True, nogil=True)
def sphere_obstacle_proximities(T, element_links, element_centres, element_radii, moving,
                                sphere_starts, sphere_counts, sphere_links, sphere_local,
                                sphere_radii, deviation, kinds, rotations, translations,
                                sizes, bound_centres, bound_radii, cutoff, link_count):
    """Nearest points of links and analytic obstacles, measured on the fitted spheres.

    Obstacles of kind < 0 (meshes) are skipped. Per (moving element, obstacle) pair whose
    bounding spheres are within the obstacle's ``cutoff``: the smallest signed distance of
    the element's spheres to the obstacle. Per (link, obstacle) the nearest of its elements
    is kept when closer than the cutoff.

    Returns:
        (links, obstacles, distances, points on the links, points on the obstacles, ∇ρ) of
        the kept pairs, and the (elements, obstacles) pairs whose distance less the
        element's deviation is <= 0, which may touch.
    """
    count_obstacles = kinds.shape[0]
    best = np.full((link_count, count_obstacles), np.inf)
    best_sphere = np.full((link_count, count_obstacles), -1)
    contact_elements = np.empty(moving.shape[0] * count_obstacles, dtype=np.int64)
    contact_obstacles = np.empty(moving.shape[0] * count_obstacles, dtype=np.int64)
    contacts = 0
    world = _world_points(T, sphere_links, sphere_local)  # every sphere: a microsecond
    centres = _world_points(T, element_links, element_centres)
    for e in moving:
        link = element_links[e]
        first = sphere_starts[e]
        for ob in range(count_obstacles):
            gap = _gap(centres[e], element_radii[e], bound_centres[ob], bound_radii[ob])
            if kinds[ob] < 0 or gap >= cutoff[ob]:
                continue  # a mesh obstacle (FCL measures it) or out of reach
            nearest, which = _nearest_to_obstacle(
                world, sphere_radii, first, sphere_counts[e], kinds[ob], rotations[ob],
                translations[ob], sizes[ob], -np.inf)
            if nearest - deviation[e] <= 0.0:
                contact_elements[contacts] = e
                contact_obstacles[contacts] = ob
                contacts += 1
            if nearest < cutoff[ob] and nearest < best[link, ob]:
                best[link, ob] = nearest
                best_sphere[link, ob] = which
    links, obstacles, distances, p_link, p_other, directions = _proximity_rows(best_sphere)
    k = 0
    for link in range(link_count):
        for ob in range(count_obstacles):
            s = best_sphere[link, ob]
            if s < 0:
                continue
            _obstacle_surface(kinds[ob], rotations[ob], translations[ob], sizes[ob], world[s],
                              p_other[k], directions[k])
            links[k], obstacles[k], distances[k] = link, ob, best[link, ob]
            for i in range(3):
                p_link[k, i] = world[s, i] - sphere_radii[s] * directions[k, i]
            k += 1
    return (links, obstacles, distances, p_link, p_other, directions,
            contact_elements[:contacts].copy(), contact_obstacles[:contacts].copy())


@numba.njit(cache=True)
def _spheres_near(world, radii, start, count, centre, radius, reach, out):
    """Write to ``out`` the spheres start..start+count within ``reach`` of a sphere; how many."""
    kept = 0
    for s in range(start, start + count):
        d = math.sqrt((world[s, 0] - centre[0]) ** 2 + (world[s, 1] - centre[1]) ** 2 +
                      (world[s, 2] - centre[2]) ** 2) - radii[s] - radius
        if d < reach:
            out[kept] = s
            kept += 1
    return kept


@numba.njit(cache=True)
def _nearest_between(world, centres, element_radii, sphere_starts, sphere_counts, radii, i, j,
                     reach, enough, near_a, near_b):
    """The smallest distance between a sphere of element i and one of element j, and which.

    Only spheres within ``reach`` of the other element's bounding sphere are compared (the
    spheres lie inside it, so the others are farther than ``reach`` from every sphere of
    it); stops at the first pair at most ``enough`` apart (-inf: never). ``near_a`` and
    ``near_b`` are scratch arrays of the sphere count.
    """
    count_a = _spheres_near(world, radii, sphere_starts[i], sphere_counts[i], centres[j],
                            element_radii[j], reach, near_a)
    count_b = _spheres_near(world, radii, sphere_starts[j], sphere_counts[j], centres[i],
                            element_radii[i], reach, near_b)
    nearest, which_a, which_b = np.inf, -1, -1
    for x in range(count_a):
        a = near_a[x]
        for y in range(count_b):
            b = near_b[y]
            d = math.sqrt((world[a, 0] - world[b, 0]) ** 2 + (world[a, 1] - world[b, 1]) ** 2
                          + (world[a, 2] - world[b, 2]) ** 2) - radii[a] - radii[b]
            if d < nearest:
                nearest, which_a, which_b = d, a, b
                if d <= enough:
                    return nearest, which_a, which_b
    return nearest, which_a, which_b


@numba.njit(cache=True, nogil=True)
def sphere_self_proximities(T, element_links, element_centres, element_radii, pair_i, pair_j,
                            sphere_starts, sphere_counts, sphere_links, sphere_local,
                            sphere_radii, deviation, cutoff, link_count):
    """Nearest points of checked link pairs, measured on the fitted spheres.

    Per checked element pair (pair_i[k], pair_j[k]) whose bounding spheres are within
    ``cutoff``: the smallest distance between a sphere of each, where only spheres within
    ``cutoff`` (or both deviations, if more) of the other element's bounding sphere are
    compared: the spheres lie inside it, so the others can be neither nearer than
    ``cutoff`` nor in contact. Per link pair the nearest element pair is kept when closer
    than ``cutoff``.

    Returns:
        (first links, second links, distances, points on the first, points on the second,
        ∇ρ of the first: unit, from the second toward it) of the kept pairs, and the
        indices of the element pairs whose distance less both deviations is <= 0.
    """
    S = sphere_links.shape[0]
    world = _world_points(T, sphere_links, sphere_local)
    centres = _world_points(T, element_links, element_centres)
    best = np.full((link_count, link_count), np.inf)
    best_a = np.full((link_count, link_count), -1)
    best_b = np.full((link_count, link_count), -1)
    contacts = np.empty(pair_i.shape[0], dtype=np.int64)
    contact_count = 0
    near_a = np.empty(S, dtype=np.int64)
    near_b = np.empty(S, dtype=np.int64)
    for k in range(pair_i.shape[0]):
        i, j = pair_i[k], pair_j[k]
        gap = _gap(centres[i], element_radii[i], centres[j], element_radii[j])
        if gap >= cutoff:
            continue
        nearest, which_a, which_b = _nearest_between(
            world, centres, element_radii, sphere_starts, sphere_counts, sphere_radii, i, j,
            max(cutoff, deviation[i] + deviation[j]), -np.inf, near_a, near_b)
        if nearest - deviation[i] - deviation[j] <= 0.0:
            contacts[contact_count] = k
            contact_count += 1
        la, lb = element_links[i], element_links[j]
        if nearest < cutoff and nearest < best[la, lb]:
            best[la, lb] = nearest
            best_a[la, lb] = which_a
            best_b[la, lb] = which_b
    first, second, distances, p_first, p_second, directions = _proximity_rows(best_a)
    k = 0
    for la in range(link_count):
        for lb in range(link_count):
            a, b = best_a[la, lb], best_b[la, lb]
            if a < 0:
                continue
            ox, oy, oz = world[a, 0] - world[b, 0], world[a, 1] - world[b, 1], \
                world[a, 2] - world[b, 2]
            norm = math.sqrt(ox * ox + oy * oy + oz * oz)
            ox, oy, oz = (ox / norm, oy / norm, oz / norm) if norm > 1e-12 else (0.0, 0.0, 1.0)
            first[k], second[k], distances[k] = la, lb, best[la, lb]
            directions[k, 0], directions[k, 1], directions[k, 2] = ox, oy, oz
            for i in range(3):
                p_first[k, i] = world[a, i] - sphere_radii[a] * directions[k, i]
                p_second[k, i] = world[b, i] + sphere_radii[b] * directions[k, i]
            k += 1
    return first, second, distances, p_first, p_second, directions, \
        contacts[:contact_count].copy()


@numba.njit(cache=True)
def _sphere_contacts(T, spheres, obstacles, padding, self_collision):
    """The pairs at poses ``T`` that the fitted spheres cannot keep ``padding`` apart.

    Element-obstacle pairs (every element, the fixed ones too; bounding spheres within
    ``padding``) whose nearest sphere less the element's deviation is within ``padding``, or
    whose obstacle is a mesh (FCL measures it); with ``self_collision``, checked element
    pairs whose nearest spheres less both deviations touch (self contact has no padding).
    The others are clear: a hull is not farther than its spheres less the deviation (as
    measured on samples of the hull; the exact check does not rely on it).
    Returns (elements, obstacles) and the indices of the checked pairs.
    """
    (element_links, element_centres, element_radii, moving, sphere_starts, sphere_counts,
     sphere_links, sphere_local, sphere_radii, deviation, pair_i, pair_j) = spheres
    kinds, rotations, translations, sizes, bound_centres, bound_radii = obstacles
    world = _world_points(T, sphere_links, sphere_local)
    centres = _world_points(T, element_links, element_centres)
    count_obstacles = kinds.shape[0]
    elements = np.empty(element_links.shape[0] * count_obstacles, dtype=np.int64)
    columns = np.empty(element_links.shape[0] * count_obstacles, dtype=np.int64)
    found = 0
    for e in range(element_links.shape[0]):
        for ob in range(count_obstacles):
            gap = _gap(centres[e], element_radii[e], bound_centres[ob], bound_radii[ob])
            if gap > padding:
                continue
            if kinds[ob] >= 0:
                nearest, _ = _nearest_to_obstacle(
                    world, sphere_radii, sphere_starts[e], sphere_counts[e], kinds[ob],
                    rotations[ob], translations[ob], sizes[ob], padding + deviation[e])
                if nearest - deviation[e] > padding:
                    continue
            elements[found], columns[found] = e, ob
            found += 1
    pairs = np.empty(pair_i.shape[0] if self_collision else 0, dtype=np.int64)
    touching = 0
    near_a = np.empty(sphere_links.shape[0], dtype=np.int64)
    near_b = np.empty(sphere_links.shape[0], dtype=np.int64)
    for k in range(pairs.shape[0]):
        i, j = pair_i[k], pair_j[k]
        gap = _gap(centres[i], element_radii[i], centres[j], element_radii[j])
        if gap > 0.0:
            continue
        both = deviation[i] + deviation[j]
        nearest, _, _ = _nearest_between(world, centres, element_radii, sphere_starts,
                                         sphere_counts, sphere_radii, i, j, both, both,
                                         near_a, near_b)
        if nearest - both <= 0.0:
            pairs[touching] = k
            touching += 1
    return elements[:found].copy(), columns[:found].copy(), pairs[:touching].copy()


@numba.njit(cache=True, nogil=True)
def first_sphere_contact(Q, start, kinematics, spheres, obstacles, padding, self_collision):
    """The first of configurations Q[start:] with pairs its spheres cannot clear, or -1.

    Returns its index and the pairs (``_sphere_contacts``) for FCL to decide.
    """
    for k in range(start, Q.shape[0]):
        T, _, _ = forward_kinematics(Q[k:k + 1], *kinematics)
        elements, columns, pairs = _sphere_contacts(T[0], spheres, obstacles, padding,
                                                    self_collision)
        if elements.shape[0] or pairs.shape[0]:
            return k, elements, columns, pairs
    none = np.zeros(0, dtype=np.int64)
    return -1, none, none, none


@numba.njit(cache=True)
def _variable_jacobian(J, z, o, moves, revolute, point):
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
def point_jacobians(z, o, moves, revolute, A, links, points):
    """Jacobians (P, 3, n) of world points on links ``links``: the variable Jacobian @ A."""
    J = np.empty((3, z.shape[0]))
    out = np.zeros((links.shape[0], 3, A.shape[1]))
    for p in range(links.shape[0]):
        _variable_jacobian(J, z, o, moves[links[p]], revolute, points[p])
        for r in range(3):
            for v in range(z.shape[0]):
                if J[r, v] != 0.0:
                    for i in range(A.shape[1]):
                        out[p, r, i] += J[r, v] * A[v, i]
    return out


@numba.njit(cache=True)
def _add_point_terms(J, tau, metric, z, o, moves, revolute, point, force, weight):
    """Add J_pᵀ F_p to ``tau`` and weight J_pᵀ J_p to ``metric`` (both over variables)."""
    _variable_jacobian(J, z, o, moves, revolute, point)
    V = z.shape[0]
    for v in range(V):
        tau[v] += J[0, v] * force[0] + J[1, v] * force[1] + J[2, v] * force[2]
    if weight != 0.0:
        for v in range(V):
            for w in range(V):
                metric[v, w] += weight * (J[0, v] * J[0, w] + J[1, v] * J[1, w] +
                                          J[2, v] * J[2, w])


@numba.njit(cache=True, nogil=True)
def descent_field(q, q_goal, A, T, z, o, moves, revolute, attractive_links, attractive_local,
                  attractive_gains, goal_positions, switch_distance, links, points, distances,
                  directions, gains, influences, min_distance, joint_gain):
    """τ (n,), U and the metric M (n, n) of the workspace potential at ``q``.

    τ = Σ_i J_iᵀ F_att,i + Σ_j J_jᵀ F_rep,j (+ the joint-space pull), M = Σ_i ζ_i J_iᵀ J_i
    (+ its gain times I), with Jacobians over the joint variables mapped to the planned
    joints by ``A`` (τ = Aᵀ τ_v, M = Aᵀ M_v A: held joints drop out, mimic joints add to their
    master). ``T``, ``z``, ``o``: link poses, world joint axes and origins at q; ``moves``
    (L, V): which variables move each link; the repulsive rows (``links`` ... ``influences``)
    are the floating and fixed repulsive points with their ρ, ∇ρ, η and ρ0.
    """
    n = q.shape[0]
    V = A.shape[0]
    p_attractive = _world_points(T, attractive_links, attractive_local)
    U_att, F_att = potentials.attractive_terms(p_attractive - goal_positions, attractive_gains,
                                               switch_distance)
    U_rep, F_rep = potentials.repulsive_terms(distances, directions, gains, influences,
                                              min_distance)
    U = U_att.sum() + U_rep.sum()
    tau_v = np.zeros(V)
    metric_v = np.zeros((V, V))
    J = np.empty((3, V))
    for p in range(attractive_links.shape[0]):
        _add_point_terms(J, tau_v, metric_v, z, o, moves[attractive_links[p]], revolute,
                         p_attractive[p], F_att[p], attractive_gains[p])
    for p in range(links.shape[0]):
        _add_point_terms(J, tau_v, metric_v, z, o, moves[links[p]], revolute, points[p],
                         F_rep[p], 0.0)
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
    if joint_gain > 0.0:
        for i in range(n):
            error = q_goal[i] - q[i]
            tau[i] += joint_gain * error
            metric[i, i] += joint_gain
            U += 0.5 * joint_gain * error * error
    return tau, U, metric


@numba.njit(cache=True)
def _point_proximities(T, links, local, kinds, rotations, translations, sizes, bound_centres,
                       bound_radii, cutoff):
    """Points fixed on links against the analytic obstacles within each obstacle's cutoff.

    Returns, per (point, obstacle) pair closer than the cutoff: the point's index, the
    obstacle's, the signed distance, the point, the nearest surface point and ∇ρ (unit,
    from the surface toward the point; the outward normal of the nearest face inside).
    """
    world = _world_points(T, links, local)
    kept = np.full((links.shape[0], kinds.shape[0]), -1)
    distance = np.empty((links.shape[0], kinds.shape[0]))
    for p in range(links.shape[0]):
        for ob in range(kinds.shape[0]):
            if kinds[ob] < 0 or _gap(world[p], 0.0, bound_centres[ob], bound_radii[ob]) >= \
                    cutoff[ob]:
                continue  # a mesh obstacle (FCL measures it) or out of reach
            d = _obstacle_distance(kinds[ob], rotations[ob], translations[ob], sizes[ob],
                                   world[p, 0], world[p, 1], world[p, 2])
            if d < cutoff[ob]:
                kept[p, ob], distance[p, ob] = ob, d
    rows, obstacles, distances, points, surfaces, directions = _proximity_rows(kept)
    k = 0
    for p in range(links.shape[0]):
        for ob in range(kinds.shape[0]):
            if kept[p, ob] < 0:
                continue
            _obstacle_surface(kinds[ob], rotations[ob], translations[ob], sizes[ob], world[p],
                              surfaces[k], directions[k])
            rows[k], obstacles[k], distances[k] = p, ob, distance[p, ob]
            points[k] = world[p]
            k += 1
    return rows, obstacles, distances, points, surfaces, directions


@numba.njit(cache=True, nogil=True)
def sphere_descent_field(q, T, z, o, field, extra):
    """``descent_field`` with the floating repulsive points measured on the fitted spheres.

    One call per field evaluation: the sphere distances to the obstacles
    (``sphere_obstacle_proximities``) and, with self-collision on, between checked link pairs
    (``sphere_self_proximities``, both links pushed apart), then τ, U and M. ``T``, ``z``,
    ``o``: link poses, world joint axes and origins at q. ``field`` is
    ``PotentialField.kernel_field``: (q_goal, moves, revolute, A, attractive (links, local
    points, gains, goal positions), switch distance, spheres (element links, centres, radii,
    moving elements, sphere starts, counts, links, local centres, radii, deviations, checked
    pairs i, j), obstacles (kinds, rotations, translations, sizes, bounding centres, bounding
    radii), ρ0 and η per obstacle, floating (whether the sphere distances repel; without, they
    only find the pairs that may touch), self-collision, self ρ0, self η, minimum distance,
    joint gain, link count, the fixed repulsive points' links and local positions, measured
    against the analytic obstacles here). ``extra`` rows as ``descent_field`` takes them
    (mesh obstacles).

    Returns τ, U, M and the pairs that may touch: (elements, obstacles) and checked pairs.
    """
    (q_goal, moves, revolute, A, attractive, switch_distance, spheres, obstacles, cutoff,
     obstacle_gain, floating, self_collision, self_cutoff, self_gain, min_distance,
     joint_gain, link_count, fixed_links, fixed_local) = field
    (element_links, element_centres, element_radii, moving, sphere_starts, sphere_counts,
     sphere_links, sphere_local, sphere_radii, deviation, pair_i, pair_j) = spheres
    kinds, rotations, translations, sizes, bound_centres, bound_radii = obstacles
    near = sphere_obstacle_proximities(
        T, element_links, element_centres, element_radii, moving, sphere_starts,
        sphere_counts, sphere_links, sphere_local, sphere_radii, deviation, kinds, rotations,
        translations, sizes, bound_centres, bound_radii, cutoff, link_count)
    near_links, near_obstacles, near_distances, near_points, _, near_directions, \
        contact_elements, contact_obstacles = near
    pairs = pair_i.shape[0] if self_collision else 0
    own = sphere_self_proximities(
        T, element_links, element_centres, element_radii, pair_i[:pairs], pair_j[:pairs],
        sphere_starts, sphere_counts, sphere_links, sphere_local, sphere_radii, deviation,
        self_cutoff, link_count)
    first, second, own_distances, p_first, p_second, own_directions, self_contacts = own
    fixed_rows, fixed_obstacles, fixed_distances, p_fixed, _, fixed_directions = \
        _point_proximities(T, fixed_links, fixed_local, kinds, rotations, translations, sizes,
                           bound_centres, bound_radii, cutoff)
    extra_links, extra_points, extra_distances, extra_directions, extra_gains, \
        extra_influences = extra
    a, b = (near_links.shape[0], first.shape[0]) if floating else (0, 0)
    c = extra_links.shape[0]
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
        links[row], distances[row] = extra_links[k], extra_distances[k]
        gains[row], influences[row] = extra_gains[k], extra_influences[k]
        for i in range(3):
            points[row, i], directions[row, i] = extra_points[k, i], extra_directions[k, i]
    for k in range(f):
        row = a + 2 * b + c + k
        ob = fixed_obstacles[k]
        links[row], distances[row] = fixed_links[fixed_rows[k]], fixed_distances[k]
        gains[row], influences[row] = obstacle_gain[ob], cutoff[ob]
        for i in range(3):
            points[row, i], directions[row, i] = p_fixed[k, i], fixed_directions[k, i]
    attractive_links, attractive_local, attractive_gains, goal_positions = attractive
    tau, U, metric = descent_field(q, q_goal, A, T, z, o, moves, revolute, attractive_links,
                                   attractive_local, attractive_gains, goal_positions,
                                   switch_distance, links, points, distances, directions,
                                   gains, influences, min_distance, joint_gain)
    return tau, U, metric, contact_elements, contact_obstacles, self_contacts


# What ``descend`` returns when it stops: it took the steps it was allowed (or filled its
# path); q is within the goal tolerance; q is within the goal-connect distance (the caller
# tries the straight motion); a local minimum (no step, four halved steps touching, or a
# stalled window); the candidate's spheres could not clear some pairs (the caller asks FCL);
# the candidate needs its rows measured by the caller (mesh obstacles, fixed points).
STEPPED, AT_GOAL, NEAR_GOAL, STALLED, NEEDS_VERDICT, NEEDS_ROWS = range(6)
# How ``descend`` resumes: from the field at q (a new step); the candidate is clear (take
# it); the candidate touches (halve the step); the candidate's rows are given (evaluate it).
FROM_Q, CANDIDATE_CLEAR, CANDIDATE_TOUCHING, CANDIDATE_ROWS = range(4)
# Internal: place the candidate q + step.
_PLACE = -1


@numba.njit(cache=True, nogil=True)
def descend(resume, state, path, counters, goal, settings, kinematics, field, extra):
    """Normalized descent steps on τ, compiled: runs until an event needs the caller.

    ``state`` (q, τ and M at q, the candidate, τ and M at it, the step) is read and written
    in place, so a call resumes where the last stopped (``resume``). ``path`` (capacity, n)
    holds the accepted configurations, ``counters[0]`` of them; ``counters[1]`` counts the
    halvings of the current step, ``counters[2]`` the steps of this call, up to
    ``counters[3]``. ``settings``: (lower, upper, step size α, use the metric, its damping,
    goal tolerance, goal-connect distance, connect only below this distance, stall window,
    rows from the caller). ``kinematics``: ``RobotModel.kernel_kinematics``; ``field``:
    ``PotentialField.kernel_field``; ``extra``: the candidate's rows, with CANDIDATE_ROWS.

    A step is the damped Gauss-Newton step (M + λI)⁻¹ τ, cut to length α (or τ scaled to
    length α without the metric), clipped to the joint limits; a candidate that touches is
    halved up to three times. The window test: over the last ``window`` steps, little
    motion (under a tenth of window·α) and little approach to the goal (under a tenth of
    window·α) is a stall.

    Returns the event and, with NEEDS_VERDICT, the pairs FCL must decide (the contact pairs
    of ``sphere_descent_field``).
    """
    q, tau, metric, candidate, candidate_tau, candidate_metric, step = state
    (lower, upper, alpha, use_metric, damping, goal_tolerance, connect_distance,
     connect_below, window, rows_from_caller) = settings
    n = q.shape[0]
    no_pairs = np.zeros(0, dtype=np.int64)
    Q = np.empty((1, n))
    phase = resume
    while True:
        if phase == FROM_Q:
            error = 0.0
            for i in range(n):
                error += (goal[i] - q[i]) ** 2
            error = math.sqrt(error)
            if error <= goal_tolerance:
                return AT_GOAL, no_pairs, no_pairs, no_pairs
            if error <= connect_distance and error < connect_below:
                return NEAR_GOAL, no_pairs, no_pairs, no_pairs
            if counters[2] >= counters[3] or counters[0] >= path.shape[0]:
                return STEPPED, no_pairs, no_pairs, no_pairs
            counters[2] += 1
            if use_metric:
                damped = metric.copy()
                for i in range(n):
                    damped[i, i] += damping
                step[:] = np.linalg.solve(damped, tau)
            else:
                step[:] = tau
            norm = math.sqrt(np.sum(step * step))
            if not norm > 1e-12:
                return STALLED, no_pairs, no_pairs, no_pairs
            # Normalized step of length α; a shorter Gauss-Newton step is taken whole.
            if not use_metric or norm > alpha:
                for i in range(n):
                    step[i] *= alpha / norm
            counters[1] = 0
            phase = _PLACE
        elif phase == _PLACE:
            for i in range(n):
                candidate[i] = min(max(q[i] + step[i], lower[i]), upper[i])
            if rows_from_caller:
                return NEEDS_ROWS, no_pairs, no_pairs, no_pairs
            phase = CANDIDATE_ROWS
        elif phase == CANDIDATE_ROWS:
            Q[0] = candidate
            T, z, o = forward_kinematics(Q, *kinematics)
            found = sphere_descent_field(candidate, T[0], z[0], o[0], field, extra)
            candidate_tau[:] = found[0]
            candidate_metric[:] = found[2]
            elements, columns, self_pairs = found[3], found[4], found[5]
            if elements.shape[0] or self_pairs.shape[0]:
                return NEEDS_VERDICT, elements, columns, self_pairs
            phase = CANDIDATE_CLEAR
        elif phase == CANDIDATE_TOUCHING:
            counters[1] += 1
            if counters[1] >= 4:
                return STALLED, no_pairs, no_pairs, no_pairs
            for i in range(n):
                step[i] *= 0.5
            phase = _PLACE
        else:  # CANDIDATE_CLEAR: take the step
            q[:] = candidate
            tau[:] = candidate_tau
            metric[:] = candidate_metric
            filled = counters[0]
            path[filled] = q
            counters[0] = filled + 1
            phase = FROM_Q
            if filled >= window:
                before = path[filled - window]
                progress = math.sqrt(np.sum((q - before) ** 2))
                approach = math.sqrt(np.sum((goal - before) ** 2)) - \
                    math.sqrt(np.sum((goal - q) ** 2))
                if progress < 0.1 * window * alpha and approach < 0.1 * window * alpha:
                    # Stalled or creeping: little motion and little approach over a window.
                    return STALLED, no_pairs, no_pairs, no_pairs
