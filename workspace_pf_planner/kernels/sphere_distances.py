# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Compiled distances of the fitted spheres: to the analytic obstacles and to each other.

A descent iteration measures a few hundred fitted spheres (``geometry.fitted_spheres``)
against the obstacles and each other; as numpy calls on arrays of a few dozen elements the
per-call cost, not the arithmetic, would set the time, so these are plain compiled loops.
Per (element, obstacle) or checked element pair, only pairs whose bounding spheres come
within reach are measured; the nearest pair per (link, obstacle) or link pair becomes a
repulsive row, and the pairs the spheres cannot clear (less the element's deviation) go to
FCL (``CollisionWorld.sphere_contact``).
"""

import math

import numba
import numpy as np

from .buffers import doubled
from .codes import ObstacleKind
from .hull_bounds import hull_box_bound
from .kinematics import forward_kinematics, world_points
from .obstacle_grid import grid_candidates


@numba.njit(cache=True, inline='always')
def _gap(a, radius_a, b, radius_b):
    """Distance between spheres centred at a and b (3,): negative where they overlap."""
    return math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2) - \
        radius_a - radius_b


@numba.njit(cache=True, inline='always')
def placed_shape(R, t, size):
    """An obstacle's pose (R, t) and size as one tuple of scalars, for ``placed_distance``.

    ``size``: half extents (box), (radius, half length, 0) (cylinder about its z axis),
    (radius, 0, 0) (sphere). Read once per obstacle: a loop of distances that reads them
    from the arrays at every point is several times slower (the loads are not hoisted).
    """
    return (R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2], R[2, 0], R[2, 1], R[2, 2],
            t[0], t[1], t[2], size[0], size[1], size[2])


@numba.njit(cache=True, inline='always')
def placed_distance(kind, shape, x, y, z):
    """Signed distance of point (x, y, z) to an analytic obstacle (``placed_shape``)."""
    dx, dy, dz = x - shape[9], y - shape[10], z - shape[11]
    if kind == ObstacleKind.SPHERE:
        return math.sqrt(dx * dx + dy * dy + dz * dz) - shape[12]
    lx = shape[0] * dx + shape[3] * dy + shape[6] * dz
    ly = shape[1] * dx + shape[4] * dy + shape[7] * dz
    lz = shape[2] * dx + shape[5] * dy + shape[8] * dz
    if kind == ObstacleKind.BOX:
        qx, qy, qz = abs(lx) - shape[12], abs(ly) - shape[13], abs(lz) - shape[14]
        outside = math.sqrt(max(qx, 0.0) ** 2 + max(qy, 0.0) ** 2 + max(qz, 0.0) ** 2)
        return outside + min(max(qx, max(qy, qz)), 0.0)
    radial = math.sqrt(lx * lx + ly * ly) - shape[12]
    axial = abs(lz) - shape[13]
    outside = math.sqrt(max(radial, 0.0) ** 2 + max(axial, 0.0) ** 2)
    return outside + min(max(radial, axial), 0.0)


@numba.njit(cache=True)
def _obstacle_distance(kind, R, t, size, x, y, z):
    """Signed distance of point (x, y, z) to an analytic obstacle (``placed_shape``)."""
    return placed_distance(kind, placed_shape(R, t, size), x, y, z)


@numba.njit(cache=True)
def _obstacle_surface(kind, R, t, size, point, surface, normal):
    """Write the nearest surface point of an analytic obstacle to ``point``, and ∇ρ there.

    ∇ρ (unit) points from the surface toward the point; inside, it is the outward normal of
    the nearest face. ``surface`` and ``normal`` (3,) receive them.
    """
    dx, dy, dz = point[0] - t[0], point[1] - t[1], point[2] - t[2]
    if kind == ObstacleKind.SPHERE:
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
    if kind == ObstacleKind.BOX:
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


@numba.njit(cache=True, inline='always')
def _nearest_to_obstacle(world, radii, start, count, kind, R, t, size, enough):
    """The smallest signed distance of spheres start..start+count to an obstacle, and which.

    Stops at the first sphere at most ``enough`` away (-inf: never).
    """
    nearest, which = np.inf, -1
    shape = placed_shape(R, t, size)
    for s in range(start, start + count):
        d = placed_distance(kind, shape, world[s, 0], world[s, 1], world[s, 2]) - radii[s]
        if d < nearest:
            nearest, which = d, s
            if d <= enough:
                break
    return nearest, which


@numba.njit(cache=True, inline='always')
def _element_gap(centre, radius, kind, R, t, size):
    """A lower bound of an element's spheres' distance to an analytic obstacle.

    Its bounding sphere's (which holds them): one distance where the spheres cost dozens.
    """
    return _obstacle_distance(kind, R, t, size, centre[0], centre[1], centre[2]) - radius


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
def sphere_obstacle_proximities(T, spheres, obstacles, grid, cutoff):
    """Nearest points of links and analytic obstacles, measured on the fitted spheres.

    ``T`` (L, 4, 4): link poses; ``spheres``, ``obstacles``: ``Spheres`` and ``Obstacles``
    bundles, ``grid`` their ``ObstacleGrid`` (only the obstacles it lists within the largest
    cutoff of an element are looked at); ``cutoff`` (O,) [m]: each obstacle's reach.
    Obstacles of kind < 0 (meshes) are
    skipped. Per (moving element, obstacle) pair whose bounding spheres are within the
    obstacle's ``cutoff``: the smallest signed distance of the element's spheres to the
    obstacle. Per (link, obstacle) the nearest of its elements is kept when closer than the
    cutoff.

    Returns:
        (links, obstacles, distances, points on the links, points on the obstacles, ∇ρ) of
        the kept pairs, and the (elements, obstacles) pairs whose distance less the
        element's deviation is <= 0, which may touch.
    """
    kinds, rotations, translations, sizes = (obstacles.kinds, obstacles.rotations,
                                             obstacles.translations, obstacles.sizes)
    element_links, sphere_radii = spheres.element_links, spheres.sphere_radii
    moving, deviation = spheres.moving, spheres.deviation
    count_obstacles = kinds.shape[0]
    # The kept (link, obstacle) pairs, a chain of them per obstacle (a few links each): a
    # cloud's thousands of boxes must not cost an entry per link and box.
    pair_links = np.empty(16, dtype=np.int64)
    pair_obstacles = np.empty(16, dtype=np.int64)
    pair_spheres = np.empty(16, dtype=np.int64)
    pair_next = np.empty(16, dtype=np.int64)
    pair_distances = np.empty(16)
    chain = np.full(count_obstacles, -1, dtype=np.int64)
    pairs = 0
    contact_elements = np.empty(16, dtype=np.int64)
    contact_obstacles = np.empty(16, dtype=np.int64)
    contacts = 0
    world = world_points(T, spheres.sphere_links, spheres.sphere_local)
    centres = world_points(T, element_links, spheres.element_centres)
    widest = 0.0
    for ob in range(count_obstacles):
        widest = max(widest, cutoff[ob])
    stamp = np.full(count_obstacles, -1, dtype=np.int64)
    listed = np.empty(count_obstacles, dtype=np.int64)
    for e in moving:
        link = element_links[e]
        first = spheres.sphere_starts[e]
        near = grid_candidates(grid, centres[e, 0], centres[e, 1], centres[e, 2],
                               spheres.element_radii[e] + widest, stamp, e, listed)
        for c in range(near):
            ob = listed[c]
            gap = _gap(centres[e], spheres.element_radii[e], obstacles.bound_centres[ob],
                       obstacles.bound_radii[ob])
            if kinds[ob] < 0 or gap >= cutoff[ob] or _element_gap(
                    centres[e], spheres.element_radii[e], kinds[ob], rotations[ob],
                    translations[ob], sizes[ob]) >= cutoff[ob]:
                continue  # a mesh obstacle (FCL measures it) or out of reach
            nearest, which = _nearest_to_obstacle(
                world, sphere_radii, first, spheres.sphere_counts[e], kinds[ob], rotations[ob],
                translations[ob], sizes[ob], -np.inf)
            if nearest - deviation[e] <= 0.0:
                if contacts == contact_elements.shape[0]:
                    contact_elements = doubled(contact_elements)
                    contact_obstacles = doubled(contact_obstacles)
                contact_elements[contacts] = e
                contact_obstacles[contacts] = ob
                contacts += 1
            if nearest >= cutoff[ob]:
                continue
            p = chain[ob]
            while p >= 0 and pair_links[p] != link:
                p = pair_next[p]
            if p < 0:
                if pairs == pair_links.shape[0]:
                    pair_links, pair_obstacles = doubled(pair_links), doubled(pair_obstacles)
                    pair_spheres, pair_next = doubled(pair_spheres), doubled(pair_next)
                    pair_distances = doubled(pair_distances)
                p = pairs
                pairs += 1
                pair_links[p], pair_obstacles[p], pair_next[p] = link, ob, chain[ob]
                pair_distances[p] = np.inf
                chain[ob] = p
            if nearest < pair_distances[p]:
                pair_distances[p], pair_spheres[p] = nearest, which
    # In (link, obstacle) order, as the sums of the field have always taken them.
    order = np.argsort(pair_links[:pairs] * count_obstacles + pair_obstacles[:pairs])
    links = np.empty(pairs, dtype=np.int64)
    found = np.empty(pairs, dtype=np.int64)
    distances = np.empty(pairs)
    p_link = np.empty((pairs, 3))
    p_other = np.empty((pairs, 3))
    directions = np.empty((pairs, 3))
    for k in range(pairs):
        p = order[k]
        ob, s = pair_obstacles[p], pair_spheres[p]
        _obstacle_surface(kinds[ob], rotations[ob], translations[ob], sizes[ob], world[s],
                          p_other[k], directions[k])
        links[k], found[k], distances[k] = pair_links[p], ob, pair_distances[p]
        for i in range(3):
            p_link[k, i] = world[s, i] - sphere_radii[s] * directions[k, i]
    return (links, found, distances, p_link, p_other, directions,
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
def sphere_self_proximities(T, spheres, self_collision, cutoff, link_count):
    """Nearest points of checked link pairs, measured on the fitted spheres.

    ``T`` (L, 4, 4): link poses; ``spheres``: a ``Spheres`` bundle, whose checked pairs are
    measured with ``self_collision`` (none without). Per checked element pair (pair_i[k],
    pair_j[k]) whose bounding spheres are within ``cutoff`` [m]: the smallest distance
    between a sphere of each, where only spheres within ``cutoff`` (or both deviations, if
    more) of the other element's bounding sphere are compared: the spheres lie inside it, so
    the others can be neither nearer than ``cutoff`` nor in contact. Per link pair the
    nearest element pair is kept when closer than ``cutoff``.

    Returns:
        (first links, second links, distances, points on the first, points on the second,
        ∇ρ of the first: unit, from the second toward it) of the kept pairs, and the
        indices of the element pairs whose distance less both deviations is <= 0.
    """
    pairs = spheres.pair_i.shape[0] if self_collision else 0
    pair_i, pair_j = spheres.pair_i[:pairs], spheres.pair_j[:pairs]
    element_links, element_radii = spheres.element_links, spheres.element_radii
    sphere_radii, deviation = spheres.sphere_radii, spheres.deviation
    S = spheres.sphere_links.shape[0]
    world = world_points(T, spheres.sphere_links, spheres.sphere_local)
    centres = world_points(T, element_links, spheres.element_centres)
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
            world, centres, element_radii, spheres.sphere_starts, spheres.sphere_counts,
            sphere_radii, i, j, max(cutoff, deviation[i] + deviation[j]), -np.inf, near_a,
            near_b)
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
def point_obstacle_proximities(T, links, local, obstacles, cutoff):
    """Points fixed on links against the analytic obstacles within each obstacle's cutoff.

    ``links`` (F,), ``local`` (F, 3) [m]: the points' links and positions in them;
    ``obstacles``: an ``Obstacles`` bundle; ``cutoff`` (O,) [m]: each obstacle's reach.

    Returns, per (point, obstacle) pair closer than the cutoff: the point's index, the
    obstacle's, the signed distance, the point, the nearest surface point and ∇ρ (unit,
    from the surface toward the point; the outward normal of the nearest face inside).
    """
    kinds, rotations, translations, sizes = (obstacles.kinds, obstacles.rotations,
                                             obstacles.translations, obstacles.sizes)
    world = world_points(T, links, local)
    kept = np.full((links.shape[0], kinds.shape[0]), -1)
    distance = np.empty((links.shape[0], kinds.shape[0]))
    for p in range(links.shape[0]):
        for ob in range(kinds.shape[0]):
            if kinds[ob] < 0 or _gap(world[p], 0.0, obstacles.bound_centres[ob],
                                     obstacles.bound_radii[ob]) >= cutoff[ob]:
                continue  # a mesh obstacle (FCL measures it) or out of reach
            d = _obstacle_distance(kinds[ob], rotations[ob], translations[ob], sizes[ob],
                                   world[p, 0], world[p, 1], world[p, 2])
            if d < cutoff[ob]:
                kept[p, ob], distance[p, ob] = ob, d
    rows, found, distances, points, surfaces, directions = _proximity_rows(kept)
    k = 0
    for p in range(links.shape[0]):
        for ob in range(kinds.shape[0]):
            if kept[p, ob] < 0:
                continue
            _obstacle_surface(kinds[ob], rotations[ob], translations[ob], sizes[ob], world[p],
                              surfaces[k], directions[k])
            rows[k], found[k], distances[k] = p, ob, distance[p, ob]
            points[k] = world[p]
            k += 1
    return rows, found, distances, points, surfaces, directions


@numba.njit(cache=True)
def _sphere_contacts(T, spheres, covers, obstacles, grid, padding, self_collision, stamp,
                     listed, mark):
    """The pairs at poses ``T`` that the fitted spheres cannot keep ``padding`` apart.

    Element-obstacle pairs (every element, the fixed ones too; bounding spheres within
    ``padding``) whose nearest sphere less the element's deviation is within ``padding`` and
    whose hull the vertices do not bound beyond it (``hull_box_bound``, boxes), or whose
    obstacle is a mesh (FCL measures it); with ``self_collision``, checked element
    pairs whose nearest spheres less both deviations touch (self contact has no padding).
    The others are clear: a hull is not farther than its spheres less the deviation (as
    measured on samples of the hull; the exact check does not rely on it).
    Only the obstacles ``grid`` lists near an element's bounding sphere are looked at
    (``stamp``, ``listed``: its scratch arrays (O,); ``mark``: this call's first query).
    Returns (elements, obstacles) and the indices of the checked pairs.
    """
    kinds, element_links, deviation = obstacles.kinds, spheres.element_links, spheres.deviation
    element_radii, sphere_radii = spheres.element_radii, spheres.sphere_radii
    sphere_starts, sphere_counts = spheres.sphere_starts, spheres.sphere_counts
    pair_i, pair_j = spheres.pair_i, spheres.pair_j
    world = world_points(T, spheres.sphere_links, spheres.sphere_local)
    centres = world_points(T, element_links, spheres.element_centres)
    count_obstacles = kinds.shape[0]
    elements = np.empty(element_links.shape[0] * count_obstacles, dtype=np.int64)
    columns = np.empty(element_links.shape[0] * count_obstacles, dtype=np.int64)
    found = 0
    for e in range(element_links.shape[0]):
        near = grid_candidates(grid, centres[e, 0], centres[e, 1], centres[e, 2],
                               element_radii[e] + padding, stamp, mark + e, listed)
        for c in range(near):
            ob = listed[c]
            gap = _gap(centres[e], element_radii[e], obstacles.bound_centres[ob],
                       obstacles.bound_radii[ob])
            if gap > padding:
                continue
            if kinds[ob] >= 0:
                if _element_gap(centres[e], element_radii[e], kinds[ob], obstacles.rotations[ob],
                                obstacles.translations[ob], obstacles.sizes[ob]) > padding:
                    continue
                nearest, _ = _nearest_to_obstacle(
                    world, sphere_radii, sphere_starts[e], sphere_counts[e], kinds[ob],
                    obstacles.rotations[ob], obstacles.translations[ob], obstacles.sizes[ob],
                    padding + deviation[e])
                if nearest - deviation[e] > padding:
                    continue
                # The hull farther than the padding is clear as FCL would find it.
                if hull_box_bound(T[element_links[e]], e, ob, covers, obstacles,
                                  -np.inf) > padding:
                    continue
            elements[found], columns[found] = e, ob
            found += 1
    pairs = np.empty(pair_i.shape[0] if self_collision else 0, dtype=np.int64)
    touching = 0
    near_a = np.empty(spheres.sphere_links.shape[0], dtype=np.int64)
    near_b = np.empty(spheres.sphere_links.shape[0], dtype=np.int64)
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
def first_sphere_contact(Q, start, kinematics, spheres, covers, obstacles, grid, padding,
                         self_collision):
    """The first of configurations Q[start:] with pairs its spheres cannot clear, or -1.

    ``kinematics``, ``spheres``, ``covers``, ``obstacles``, ``grid``: ``Kinematics``,
    ``Spheres``, ``ElementCovers`` (the hull vertices), ``Obstacles`` and their
    ``ObstacleGrid``. Returns its index and the pairs (``_sphere_contacts``) for FCL to
    decide.
    """
    stamp = np.full(obstacles.kinds.shape[0], -1, dtype=np.int64)
    listed = np.empty(obstacles.kinds.shape[0], dtype=np.int64)
    queries = spheres.element_links.shape[0]
    for k in range(start, Q.shape[0]):
        T, _, _ = forward_kinematics(Q[k:k + 1], kinematics)
        elements, columns, pairs = _sphere_contacts(T[0], spheres, covers, obstacles, grid,
                                                    padding, self_collision, stamp, listed,
                                                    (k - start) * queries)
        if elements.shape[0] or pairs.shape[0]:
            return k, elements, columns, pairs
    none = np.zeros(0, dtype=np.int64)
    return -1, none, none, none
