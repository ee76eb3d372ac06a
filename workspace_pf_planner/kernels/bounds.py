# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Compiled lower bounds of distances, and the travel that can close them.

The verification bounds every element-obstacle distance at hundreds of configurations and
turns each bound into the share of a motion it keeps free (``planning.advancement``). As numpy
over (configurations, elements, obstacles) arrays, most of the work is spent on pairs far
apart; these loops refine one pair at a time, only as far as a query asks: element bounding
sphere against obstacle bounding sphere, then against the exact analytic shape, then the
element's cover spheres against it; the pairs a proof still leaves open, the element's convex
hull vertices against a box. Meshes keep their bounding sphere (FCL measures them).
"""

import math
from typing import NamedTuple

import numba
import numpy as np

from .buffers import doubled
from .hull_bounds import hull_box_bound
from .obstacle_grid import grid_candidates
from .sphere_distances import placed_distance, placed_shape


class ElementCovers(NamedTuple):
    """The robot's collision elements and their cover spheres (``BroadPhase.covers``).

    Cover spheres contain every triangle of their element: distances measured on them are
    lower bounds. An element's cover spheres are consecutive.
    """

    element_links: np.ndarray  # (E,) int64: link of each collision element
    element_centres: np.ndarray  # (E, 3) [m]: bounding-sphere centre, in the link frame
    element_radii: np.ndarray  # (E,) [m]: bounding-sphere radius
    moves: np.ndarray  # (E,) bool: some planned joint moves the element (else: fixed bounds)
    cover_starts: np.ndarray  # (E,) int64: each element's first cover sphere
    cover_counts: np.ndarray  # (E,) int64: how many cover spheres each element has
    cover_links: np.ndarray  # (C,) int64: link of each cover sphere
    cover_centres: np.ndarray  # (C, 3) [m]: cover sphere centres, in the link frame
    cover_radii: np.ndarray  # (C,) [m]: cover sphere radii
    hull_starts: np.ndarray  # (E,) int64: each element's first hull vertex
    hull_counts: np.ndarray  # (E,) int64: its number of hull vertices (0: none, no hull bound)
    hull_vertices: np.ndarray  # (H, 3) [m]: convex hull vertices, in the element's link frame


class ClosingTerms(NamedTuple):
    """The robot's constants that bound how fast joint motions close distances.

    Entries of a distance list: element-obstacle pairs (element-major), then checked element
    pairs. A link point moves at most Σ_j |Δq_j|·lever_j; levers grow by at most the chain
    lengths ``element_levers`` (``MotionVerifier.safe_fraction``).
    """

    element_levers: np.ndarray  # (n, E) [m]: chain-length bound of each joint's lever
    element_joints: np.ndarray  # (E, n) float: 1 where joint j moves element e
    pair_a: np.ndarray  # (P,) int64: first element of each checked pair
    pair_b: np.ndarray  # (P,) int64: second element of each checked pair
    pair_joints: np.ndarray  # (P, n) float: 1 where joint j changes the pair's distance


@numba.njit(cache=True, nogil=True)
def _places(T, covers):
    """World centres of the elements' bounding spheres (K, E, 3) and cover spheres (K, C, 3)."""
    K = T.shape[0]
    E = covers.element_links.shape[0]
    C = covers.cover_links.shape[0]
    elements = np.empty((K, E, 3))
    spheres = np.empty((K, C, 3))
    for k in range(K):
        for e in range(E):
            M = T[k, covers.element_links[e]]
            c = covers.element_centres[e]
            for r in range(3):
                elements[k, e, r] = M[r, 0] * c[0] + M[r, 1] * c[1] + M[r, 2] * c[2] + M[r, 3]
        for s in range(C):
            M = T[k, covers.cover_links[s]]
            c = covers.cover_centres[s]
            for r in range(3):
                spheres[k, s, r] = M[r, 0] * c[0] + M[r, 1] * c[1] + M[r, 2] * c[2] + M[r, 3]
    return elements, spheres


@numba.njit(cache=True, inline='always')
def _bound_distance(kind, shape, centre, radius, x, y, z):
    """Signed distance of point (x, y, z) to an obstacle: exact, or its bounding sphere."""
    if kind < 0:  # a mesh: its bounding sphere bounds it from below
        return math.sqrt((x - centre[0]) ** 2 + (y - centre[1]) ** 2
                         + (z - centre[2]) ** 2) - radius
    return placed_distance(kind, shape, x, y, z)


@numba.njit(cache=True, inline='always')
def _refined(k, e, o, b, elements, spheres, covers, obstacles, refine_below, use_covers):
    """Refine a pair's sphere bound ``b`` (under ``refine_below``) as ``obstacle_bounds`` does.

    Called for near pairs only: a call passes the bundles' arrays (reference counts), which
    for every far pair would cost more than its bound.
    """
    kind = obstacles.kinds[o]
    shape = placed_shape(obstacles.rotations[o], obstacles.translations[o], obstacles.sizes[o])
    centre, o_radius = obstacles.bound_centres[o], obstacles.bound_radii[o]
    radius = covers.element_radii[e]
    b = max(b, _bound_distance(kind, shape, centre, o_radius, elements[k, e, 0],
                               elements[k, e, 1], elements[k, e, 2]) - radius)
    count = covers.cover_counts[e]
    if b >= refine_below or not use_covers or count == 0:
        return b
    start = covers.cover_starts[e]
    fine = np.inf
    for s in range(start, start + count):
        fine = min(fine, _bound_distance(kind, shape, centre, o_radius, spheres[k, s, 0],
                                         spheres[k, s, 1], spheres[k, s, 2])
                   - covers.cover_radii[s])
    return max(b, fine)


@numba.njit(cache=True, inline='always')
def _bound_at(k, e, o, elements, spheres, covers, obstacles, fixed_bounds, refine_below):
    """``obstacle_bounds``' bound of element e and obstacle o at pose k (cover spheres on)."""
    if not covers.moves[e]:
        return fixed_bounds[e, o]
    centres = obstacles.bound_centres
    b = math.sqrt((elements[k, e, 0] - centres[o, 0]) ** 2
                  + (elements[k, e, 1] - centres[o, 1]) ** 2
                  + (elements[k, e, 2] - centres[o, 2]) ** 2) \
        - covers.element_radii[e] - obstacles.bound_radii[o]
    if b < refine_below:
        b = _refined(k, e, o, b, elements, spheres, covers, obstacles, refine_below, True)
    return b


@numba.njit(cache=True)
def _append_pair(chords, entries, count, chord, entry):
    """Write (chord, entry) at ``count``, doubling both arrays when full; return them."""
    if count == chords.shape[0]:
        chords, entries = doubled(chords), doubled(entries)
    chords[count], entries[count] = chord, entry
    return chords, entries


@numba.njit(cache=True, nogil=True)
def obstacle_bounds(T, covers, obstacles, fixed_bounds, refine_below, use_covers):
    """Lower bounds (K, E, O) of element-obstacle distances at link poses T (K, L, 4, 4).

    Each pair is refined only while its bound is below ``refine_below`` [m]: bounding
    spheres, then the exact shape against the element's bounding sphere, then (with
    ``use_covers``) its cover spheres; the largest of these lower bounds is kept. A far pair
    costs one sphere distance. Elements no planned joint moves take ``fixed_bounds`` (E, O).

    Args:
        T: link poses (K, L, 4, 4).
        covers: an ``ElementCovers`` bundle.
        obstacles: the active obstacles (``kernels.Obstacles``).
        fixed_bounds: (E, O) [m], read for the fixed elements only.
        refine_below: [m]; inf refines every pair fully.
        use_covers: whether the cover spheres refine the bounds left below it.
    """
    K = T.shape[0]
    E = covers.element_links.shape[0]
    columns = obstacles.kinds.shape[0]
    out = np.empty((K, E, columns))
    elements, spheres = _places(T, covers)
    centres, radii = obstacles.bound_centres, obstacles.bound_radii
    for k in range(K):
        for e in range(E):
            if not covers.moves[e]:
                out[k, e, :] = fixed_bounds[e]
                continue
            x, y, z = elements[k, e, 0], elements[k, e, 1], elements[k, e, 2]
            radius = covers.element_radii[e]
            for o in range(columns):
                b = math.sqrt((x - centres[o, 0]) ** 2 + (y - centres[o, 1]) ** 2
                              + (z - centres[o, 2]) ** 2) - radius - radii[o]
                if b < refine_below:
                    b = _refined(k, e, o, b, elements, spheres, covers, obstacles,
                                 refine_below, use_covers)
                out[k, e, o] = b
    return out


@numba.njit(cache=True, nogil=True)
def near_obstacle_bounds(T, covers, obstacles, grid, fixed_bounds, refine_below, use_covers,
                         reach):
    """The pairs of ``obstacle_bounds`` at one pose whose bound is at most ``reach``.

    ``T`` (1, L, 4, 4): the link poses; ``reach`` (E,) [m] per element. Only the obstacles
    ``grid`` lists within an element's reach are measured (a bound is never below the
    bounding spheres' gap), so that no (E, O) array is built. With ``use_covers``, a bound
    the cover spheres leave under ``refine_below`` and within reach takes the hull's as well
    (``hull_box_bound``). Returns elements, obstacle columns and bounds of the pairs,
    element-major, columns ascending within an element.
    """
    E = covers.element_links.shape[0]
    A = obstacles.kinds.shape[0]
    elements, spheres = _places(T, covers)
    centres, radii = obstacles.bound_centres, obstacles.bound_radii
    stamp = np.full(A, -1, dtype=np.int64)
    listed = np.empty(A, dtype=np.int64)
    found_elements = np.empty(16, dtype=np.int64)
    found_columns = np.empty(16, dtype=np.int64)
    found_bounds = np.empty(16)
    count = 0
    for e in range(E):
        near = grid_candidates(grid, elements[0, e, 0], elements[0, e, 1], elements[0, e, 2],
                               covers.element_radii[e] + reach[e], stamp, e, listed)
        first = count
        for c in range(near):
            o = listed[c]
            if covers.moves[e]:
                b = math.sqrt((elements[0, e, 0] - centres[o, 0]) ** 2
                              + (elements[0, e, 1] - centres[o, 1]) ** 2
                              + (elements[0, e, 2] - centres[o, 2]) ** 2) \
                    - covers.element_radii[e] - radii[o]
                if b < refine_below and b <= reach[e]:
                    b = _refined(0, e, o, b, elements, spheres, covers, obstacles,
                                 refine_below, use_covers)
                    if use_covers and b < refine_below and b <= reach[e]:
                        b = hull_box_bound(T[0, covers.element_links[e]], e, o, covers,
                                           obstacles, b)
            else:
                b = fixed_bounds[e, o]
            if b > reach[e]:
                continue
            if count == found_bounds.shape[0]:
                found_elements, found_columns = doubled(found_elements), doubled(found_columns)
                found_bounds = doubled(found_bounds)
            # Kept by column within the element (insertion: a few pairs per element).
            k = count - 1
            while k >= first and found_columns[k] > o:
                found_columns[k + 1], found_bounds[k + 1] = found_columns[k], found_bounds[k]
                k -= 1
            found_elements[count] = e
            found_columns[k + 1], found_bounds[k + 1] = o, b
            count += 1
    return (found_elements[:count].copy(), found_columns[:count].copy(),
            found_bounds[:count].copy())


@numba.njit(cache=True, nogil=True)
def open_obstacle_entries(T, covers, obstacles, grid, fixed_bounds, refine_below, speed, growth,
                          scale, span):
    """``open_entries`` of the element-obstacle bounds at poses T, without their (K, E, O).

    The bounds are those of ``obstacle_bounds`` (with the cover spheres), measured pair by
    pair where they are looked at, and only for the pairs ``grid`` (an ``ObstacleGrid``)
    finds near enough to be open at some pose: a fraction under ``span`` needs a bound
    under span / scale of the travel. An entry open on those bounds takes the hull's
    (``hull_box_bound``) where they are under ``refine_below``, and is returned only if still
    open. Returns the open entries (element-major, e A + a) and their fractions (K, C).
    """
    K = T.shape[0]
    E = covers.element_links.shape[0]
    A = obstacles.kinds.shape[0]
    elements, spheres = _places(T, covers)
    centres, radii, moves = obstacles.bound_centres, obstacles.bound_radii, covers.moves
    near = np.zeros(E * A, dtype=np.bool_)
    stamp = np.full(A, -1, dtype=np.int64)
    listed = np.empty(A, dtype=np.int64)
    sigma = span / scale
    for e in range(E):
        if not moves[e]:
            continue  # its distances stay as they are: nothing closes them (fraction inf)
        for k in range(K):
            travel = sigma * speed[k if speed.shape[0] > 1 else 0, e] + \
                0.5 * sigma * sigma * growth[k if growth.shape[0] > 1 else 0, e]
            count = grid_candidates(grid, elements[k, e, 0], elements[k, e, 1],
                                    elements[k, e, 2], covers.element_radii[e] + travel,
                                    stamp, k * E + e, listed)
            for c in range(count):
                near[e * A + listed[c]] = True
    found = np.empty(E * A, dtype=np.int64)
    count = 0
    for m in range(E * A):
        if not near[m]:
            continue
        e, o = m // A, m % A
        radius = covers.element_radii[e]
        previous = np.inf
        for k in range(K):
            # The sphere bound inline: a call per far pair costs more.
            b = math.sqrt((elements[k, e, 0] - centres[o, 0]) ** 2
                          + (elements[k, e, 1] - centres[o, 1]) ** 2
                          + (elements[k, e, 2] - centres[o, 2]) ** 2) - radius - radii[o]
            if b < refine_below:
                b = _refined(k, e, o, b, elements, spheres, covers, obstacles, refine_below,
                             True)
            f = scale * _travel_fraction(b, speed[k if speed.shape[0] > 1 else 0, e],
                                         growth[k if growth.shape[0] > 1 else 0, e])
            if k > 0 and previous + f < span:
                found[count] = m
                count += 1
                break
            previous = f
    # The found entries' fractions, their bounds under refine_below raised by the hull's; an
    # entry they leave no neighbours open for is dropped.
    out = np.empty((K, count))
    kept = 0
    for c in range(count):
        e, o = found[c] // A, found[c] % A
        still = False
        for k in range(K):
            b = _bound_at(k, e, o, elements, spheres, covers, obstacles, fixed_bounds,
                          refine_below)
            if b < refine_below:
                b = hull_box_bound(T[k, covers.element_links[e]], e, o, covers, obstacles, b)
            out[k, kept] = scale * _travel_fraction(
                b, speed[k if speed.shape[0] > 1 else 0, e],
                growth[k if growth.shape[0] > 1 else 0, e])
            if k > 0 and out[k - 1, kept] + out[k, kept] < span:
                still = True
        if still:
            found[kept] = found[c]
            kept += 1
    return found[:kept].copy(), out[:, :kept].copy()


@numba.njit(cache=True, nogil=True)
def open_obstacle_chords(T, covers, obstacles, grid, fixed_bounds, refine_below, ahead_speed,
                         ahead_growth, behind_speed, behind_growth, scale):
    """``open_chords`` of the element-obstacle bounds at poses T, without their (K, E, O).

    Only the pairs ``grid`` finds near enough at a chord's first pose are measured (a
    forward fraction under 1 needs a bound under 1 / scale of the travel); a pair open on
    them takes the hull's bounds at both ends (``hull_box_bound``). Returns chords and entries
    (element-major, e A + a), in chord order.
    """
    K = T.shape[0]
    E = covers.element_links.shape[0]
    A = obstacles.kinds.shape[0]
    elements, spheres = _places(T, covers)
    centres, radii, moves = obstacles.bound_centres, obstacles.bound_radii, covers.moves
    stamp = np.full(A, -1, dtype=np.int64)
    listed = np.empty(A, dtype=np.int64)
    sigma = 1.0 / scale
    # A pair's bounds at a chord's second pose are its next chord's at the first: kept per
    # pair (the pose they are at, the bound, the hull's or NaN) to be measured once.
    memo_pose = np.full(E * A, -1, dtype=np.int64)
    memo_bound = np.empty(E * A)
    memo_hull = np.empty(E * A)
    chords = np.empty(1024, dtype=np.int64)
    entries = np.empty(1024, dtype=np.int64)
    count = 0
    for k in range(K - 1):
        for e in range(E):
            a_speed = ahead_speed[k if ahead_speed.shape[0] > 1 else 0, e]
            a_growth = ahead_growth[k if ahead_growth.shape[0] > 1 else 0, e]
            b_speed = behind_speed[k if behind_speed.shape[0] > 1 else 0, e]
            b_growth = behind_growth[k if behind_growth.shape[0] > 1 else 0, e]
            if not moves[e]:
                continue  # its distances stay as they are: nothing closes them (fraction inf)
            radius = covers.element_radii[e]
            near = grid_candidates(
                grid, elements[k, e, 0], elements[k, e, 1], elements[k, e, 2],
                radius + sigma * a_speed + 0.5 * sigma * sigma * a_growth, stamp, k * E + e,
                listed)
            for c in range(near):
                o = listed[c]
                m = e * A + o
                hull = np.nan
                if memo_pose[m] == k:
                    b, hull = memo_bound[m], memo_hull[m]
                else:
                    # The sphere bound inline: a call per far pair costs more.
                    b = math.sqrt((elements[k, e, 0] - centres[o, 0]) ** 2
                                  + (elements[k, e, 1] - centres[o, 1]) ** 2
                                  + (elements[k, e, 2] - centres[o, 2]) ** 2) \
                        - radius - radii[o]
                    if b < refine_below:
                        b = _refined(k, e, o, b, elements, spheres, covers, obstacles,
                                     refine_below, True)
                forward = scale * _travel_fraction(b, a_speed, a_growth)
                if forward >= 1.0:
                    continue
                after = _bound_at(k + 1, e, o, elements, spheres, covers, obstacles,
                                  fixed_bounds, refine_below)
                memo_pose[m], memo_bound[m], memo_hull[m] = k + 1, after, np.nan
                backward = scale * _travel_fraction(after, b_speed, b_growth)
                if forward + backward >= 1.0:
                    continue
                # Open on the spheres: the hull's bounds at both ends may still close it.
                if math.isnan(hull):
                    hull = hull_box_bound(T[k, covers.element_links[e]], e, o, covers,
                                          obstacles, b)
                forward = scale * _travel_fraction(hull, a_speed, a_growth)
                hull = hull_box_bound(T[k + 1, covers.element_links[e]], e, o, covers,
                                      obstacles, after)
                memo_hull[m] = hull
                backward = scale * _travel_fraction(hull, b_speed, b_growth)
                if forward + backward >= 1.0:
                    continue
                chords, entries = _append_pair(chords, entries, count, k, e * A + o)
                count += 1
    return chords[:count].copy(), entries[:count].copy()


@numba.njit(cache=True, nogil=True)
def closing_terms(levers, magnitudes, terms):
    """Speed and growth (K, E + P) bounding how fast joint motions close distances.

    ``levers`` (K, E, n) bound each element's points' distances from each joint's axis
    (``RobotModel.axis_lever_arms``), ``magnitudes`` (K, n) are joint motions |Δq|; either
    may have one row, broadcast along K. Column e (< E) serves every element-obstacle entry
    of element e, column E + p checked pair p. Along s·|Δq| an entry closes by at most
    s·speed + s²·growth/2 [m].
    """
    element_levers, element_joints = terms.element_levers, terms.element_joints
    pair_a, pair_b, pair_joints = terms.pair_a, terms.pair_b, terms.pair_joints
    K = max(levers.shape[0], magnitudes.shape[0])
    n, E = element_levers.shape
    P = pair_a.shape[0]
    speed = np.empty((K, E + P))
    growth = np.empty((K, E + P))
    bound = np.empty(E)
    for k in range(K):
        lever = levers[k if levers.shape[0] > 1 else 0]
        m = magnitudes[k if magnitudes.shape[0] > 1 else 0]
        for e in range(E):
            chain, v, moving = 0.0, 0.0, 0.0
            for j in range(n):
                chain += m[j] * element_levers[j, e]
                v += lever[e, j] * m[j]
                moving += m[j] * element_joints[e, j]
            bound[e] = chain
            speed[k, e] = v
            growth[k, e] = moving * chain
        for p in range(P):
            a, b = pair_a[p], pair_b[p]
            v, moving = 0.0, 0.0
            for j in range(n):
                w = pair_joints[p, j] * m[j]
                v += w * (lever[a, j] + lever[b, j])
                moving += w
            speed[k, E + p] = v
            growth[k, E + p] = moving * (bound[a] + bound[b])
    return speed, growth


@numba.njit(cache=True)
def _travel_fraction(distance, speed, growth):
    """The s with s·speed + s²·growth/2 = distance (inf: nothing closes it)."""
    if not (math.isfinite(distance) and (speed > 0.0 or growth > 0.0)):
        return np.inf
    d = max(distance, 0.0)
    fraction = 2.0 * d / (speed + math.sqrt(speed * speed + 2.0 * growth * d))
    return 0.0 if math.isnan(fraction) else fraction


@numba.njit(cache=True)
def entry_column(entry, elements, obstacles):
    """The ``closing_terms`` column of a distance list's entry."""
    pairs = elements * obstacles
    return entry // obstacles if entry < pairs else elements + entry - pairs


@numba.njit(cache=True, nogil=True)
def entry_fractions(distances, speed, growth, columns, scale):
    """``scale`` times the share of a motion each distance stays open for: (K, M).

    ``distances`` (K, M): distance bounds of M entries, ``columns`` (M,) int64 the
    ``closing_terms`` column of each; ``speed`` and ``growth`` (K, E + P) as from
    ``closing_terms`` (one row: broadcast along K). An entry nothing closes gets inf.
    """
    K, M = distances.shape
    out = np.empty((K, M))
    for k in range(K):
        ks = k if speed.shape[0] > 1 else 0
        kg = k if growth.shape[0] > 1 else 0
        for m in range(M):
            column = columns[m]
            out[k, m] = scale * _travel_fraction(distances[k, m], speed[ks, column],
                                                 growth[kg, column])
    return out


@numba.njit(cache=True, nogil=True)
def open_entries(distances, speed, growth, elements, obstacles, scale, span):
    """The entries that two neighbouring rows' fractions do not clear, and their fractions.

    ``entry_fractions`` without its (K, M) output: entry m is open when, at some k, its
    fractions at rows k and k + 1 sum to less than ``span`` (the share of the motion
    between neighbours). Returns the open entries (C,) in order and their fractions (K, C).
    """
    K, M = distances.shape
    found = np.empty(M, dtype=np.int64)
    count = 0
    for m in range(M):
        column = entry_column(m, elements, obstacles)
        previous = np.inf
        for k in range(K):
            ks = k if speed.shape[0] > 1 else 0
            kg = k if growth.shape[0] > 1 else 0
            f = scale * _travel_fraction(distances[k, m], speed[ks, column], growth[kg, column])
            if k > 0 and previous + f < span:
                found[count] = m
                count += 1
                break
            previous = f
    out = np.empty((K, count))
    for c in range(count):
        m = found[c]
        column = entry_column(m, elements, obstacles)
        for k in range(K):
            ks = k if speed.shape[0] > 1 else 0
            kg = k if growth.shape[0] > 1 else 0
            out[k, c] = scale * _travel_fraction(distances[k, m], speed[ks, column],
                                                 growth[kg, column])
    return found[:count].copy(), out


@numba.njit(cache=True, nogil=True)
def open_chords(distances, ahead_speed, ahead_growth, behind_speed, behind_growth, elements,
                obstacles, scale):
    """The (chord, entry) pairs of a polyline that its ends' bounds leave open.

    Chord k runs from row k to row k + 1 of ``distances`` (K, M); row k's fraction along the
    chord (``ahead_*``, row k) and row k + 1's back along it (``behind_*``, row k) must sum
    to 1 at least, as ``entry_fractions`` of both with ``scale``. Returns chords and
    entries (C,), in chord order, then entry order.
    """
    K, M = distances.shape
    chords = np.empty(1024, dtype=np.int64)
    entries = np.empty(1024, dtype=np.int64)
    count = 0
    for k in range(K - 1):
        ka = k if ahead_speed.shape[0] > 1 else 0
        kga = k if ahead_growth.shape[0] > 1 else 0
        kb = k if behind_speed.shape[0] > 1 else 0
        kgb = k if behind_growth.shape[0] > 1 else 0
        for m in range(M):
            column = entry_column(m, elements, obstacles)
            forward = scale * _travel_fraction(distances[k, m], ahead_speed[ka, column],
                                               ahead_growth[kga, column])
            if forward >= 1.0:
                continue
            backward = scale * _travel_fraction(distances[k + 1, m], behind_speed[kb, column],
                                                behind_growth[kgb, column])
            if forward + backward >= 1.0:
                continue
            chords, entries = _append_pair(chords, entries, count, k, m)
            count += 1
    return chords[:count].copy(), entries[:count].copy()


@numba.njit(cache=True, nogil=True)
def entry_reaches(distances, travel, columns, scale):
    """Per entry (M,), how many rows of ``travel`` (J, E + P) stay within scale·distance.

    ``travel`` [m] bounds how far each entry can close by each of J following rows;
    ``columns`` (M,) int64 is each entry's column in it.
    """
    M = distances.shape[0]
    out = np.zeros(M, dtype=np.int64)
    for m in range(M):
        column = columns[m]
        limit = scale * distances[m]
        count = 0
        for j in range(travel.shape[0]):
            if travel[j, column] <= limit:
                count += 1
        out[m] = count
    return out


@numba.njit(cache=True, nogil=True)
def column_reach(levers, motion, row, count, terms, column, limit):
    """How many rows after ``row`` one distance covers: ``closing_terms``' travel of a column.

    ``levers`` (E, n) are the row's element levers, ``motion`` (S, n) the polyline's
    accumulated joint motions; the travel to row ``row + j`` (j = 1 ... ``count``, the rows
    that exist) is speed + growth of ``closing_terms`` over ``motion[row + j] - motion[row]``.
    Returns the number of leading rows whose travel is at most ``limit`` [m] (it stops at the
    first beyond).
    """
    element_levers, element_joints = terms.element_levers, terms.element_joints
    n, E = element_levers.shape
    last = min(row + count, motion.shape[0] - 1)
    for k in range(row + 1, last + 1):
        chain, v, moving = 0.0, 0.0, 0.0
        if column < E:
            for j in range(n):
                m = motion[k, j] - motion[row, j]
                chain += m * element_levers[j, column]
                v += levers[column, j] * m
                moving += m * element_joints[column, j]
        else:
            p = column - E
            a, b = terms.pair_a[p], terms.pair_b[p]
            for j in range(n):
                m = motion[k, j] - motion[row, j]
                w = terms.pair_joints[p, j] * m
                v += w * (levers[a, j] + levers[b, j])
                moving += w
                chain += m * (element_levers[j, a] + element_levers[j, b])
        if v + moving * chain > limit:
            return k - row - 1
    return last - row


@numba.njit(cache=True, nogil=True)
def element_lever_arms(T, z, o, jacobians, covers):
    """How fast each planned joint moves each element's bounding sphere: (K, E, n).

    ``RobotModel.axis_lever_arms`` at the elements' bounding spheres, from the forward
    kinematics' link poses T (K, L, 4, 4), world joint axes z and origins o (K, V, 3)
    (``kernels.forward_kinematics``): entry (k, e, j) bounds the distance of sphere e from
    joint j's axis (revolute: from the centre to the axis line plus the radius; prismatic:
    1), 0 when the joint does not move the element's link; mimic joints add to their master.
    """
    moves, revolute, A = jacobians.moves, jacobians.revolute, jacobians.A
    K = T.shape[0]
    E = covers.element_links.shape[0]
    V, n = A.shape
    out = np.zeros((K, E, n))
    for k in range(K):
        for e in range(E):
            link = covers.element_links[e]
            M = T[k, link]
            c = covers.element_centres[e]
            x = M[0, 0] * c[0] + M[0, 1] * c[1] + M[0, 2] * c[2] + M[0, 3]
            y = M[1, 0] * c[0] + M[1, 1] * c[1] + M[1, 2] * c[2] + M[1, 3]
            w = M[2, 0] * c[0] + M[2, 1] * c[1] + M[2, 2] * c[2] + M[2, 3]
            for v in range(V):
                if not moves[link, v]:
                    continue
                lever = 1.0
                if revolute[v]:
                    rx, ry, rz = x - o[k, v, 0], y - o[k, v, 1], w - o[k, v, 2]
                    along = rx * z[k, v, 0] + ry * z[k, v, 1] + rz * z[k, v, 2]
                    lever = math.sqrt(max(rx * rx + ry * ry + rz * rz - along * along, 0.0)) \
                        + covers.element_radii[e]
                for j in range(n):
                    out[k, e, j] += lever * abs(A[v, j])
    return out
