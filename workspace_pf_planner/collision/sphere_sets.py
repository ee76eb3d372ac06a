# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Sphere sets of link elements: cover spheres (outside) and fitted spheres (inside).

Cover spheres contain every triangle of an element: distances measured on them are rigorous
lower bounds (the broad phase). Fitted spheres lie inside an element's convex shape and reach
within about ``SPHERE_TOLERANCE`` of its surface: the descent's repulsion is measured on them.
"""

import functools
from typing import Callable, NamedTuple, Sequence, Tuple

import numpy as np
import trimesh

from .shapes import element_triangles, load_convex_hull, load_mesh, shape_key

# Largest radius of the spheres that cover each link element [m]: smaller is tighter and
# costs more spheres.
COVER_RADIUS = 0.04
_MAX_COVER_SPHERES = 32
# The descent's spheres lie inside each link element's convex shape and reach within about
# this of its surface [m] (see fitted_spheres).
SPHERE_TOLERANCE = 0.01


def norms(vectors: np.ndarray) -> np.ndarray:
    """Return the Euclidean norms over a last axis of length 3 (faster than np.linalg.norm)."""
    return np.sqrt(np.square(vectors[..., 0]) + np.square(vectors[..., 1])
                   + np.square(vectors[..., 2]))


class LinkSpheres(NamedTuple):
    """Spheres of every element in their link's frame; an element's spheres are consecutive."""

    links: np.ndarray  # (S,) link index of each sphere
    centres: np.ndarray  # (S, 3) in the link frame
    radii: np.ndarray  # (S,) [m]
    starts: np.ndarray  # (E,) each element's first sphere
    counts: np.ndarray  # (E,) each element's number of spheres


def spheres_in_link_frames(elements: Sequence, links: Sequence[int],
                           spheres_of: Callable) -> LinkSpheres:
    """Return every element's spheres in its link's frame, element after element.

    Args:
        elements: the model's collision elements (E).
        links: each element's link index (E).
        spheres_of: ``spheres_of(*shape_key(element))`` gives an element's (centres, radii)
            in its own frame.
    """
    sphere_links, local, radii = [], [], []
    for element, link in zip(elements, links):
        T = element.T_link_geometry
        centres, r = spheres_of(*shape_key(element))
        local.append(centres @ T[:3, :3].T + T[:3, 3])
        radii.append(r)
        sphere_links.append(np.full(len(r), link))
    counts = np.array([len(r) for r in radii], dtype=int)
    return LinkSpheres(np.concatenate(sphere_links) if sphere_links else np.zeros(0, dtype=int),
                       np.vstack(local) if local else np.zeros((0, 3)),
                       np.concatenate(radii) if radii else np.zeros(0),
                       np.cumsum(counts) - counts, counts)


@functools.lru_cache(maxsize=256)
def element_cover(kind, size, radius, length, mesh_path, mesh_scale):
    """Return the cover spheres (centres, radii) of one element in its own frame, cached."""
    if kind == 'sphere':
        centres, radii = np.zeros((1, 3)), np.array([radius])
    else:
        mesh = None
        if kind == 'mesh':
            mesh = (*load_mesh(mesh_path, mesh_scale), *load_convex_hull(mesh_path, mesh_scale))
        vertices, faces, margin = element_triangles(kind, size, radius, length, mesh)
        centres, radii = covering_spheres(vertices, faces, COVER_RADIUS, margin)
    centres.flags.writeable = False
    radii.flags.writeable = False
    return centres, radii


@functools.lru_cache(maxsize=256)
def element_spheres(kind, size, radius, length, mesh_path, mesh_scale):
    """Return the spheres fitted in one element (centres, radii, deviation), cached.

    A mesh element gets spheres fitted to its convex hull, the shape the descent checks; a
    cylinder's deviation includes the sagitta of the prism fitted.
    """
    if kind == 'sphere':
        centres, radii, deviation = np.zeros((1, 3)), np.array([float(radius)]), 0.0
    else:
        if kind == 'mesh':
            vertices, faces = load_convex_hull(mesh_path, mesh_scale)
            margin = 0.0
        else:
            vertices, faces, margin = element_triangles(kind, size, radius, length)
        centres, radii, deviation = fitted_spheres(vertices, faces, SPHERE_TOLERANCE)
        deviation += margin
    centres.flags.writeable = False
    radii.flags.writeable = False
    return centres, radii, deviation


def covering_spheres(vertices: np.ndarray, faces: np.ndarray, max_radius: float,
                     margin: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """Return spheres whose union contains every triangle of a mesh (its surface).

    Triangles are subdivided until no edge is longer than ``max_radius``; centres are chosen
    among triangle centroids by farthest-point sampling, each triangle belongs to its nearest
    centre, and a sphere's radius reaches the farthest vertex of its triangles (a triangle
    lies in the convex hull of its vertices, so inside the sphere).

    Returns:
        centres (S, 3) and radii (S,), in the mesh frame.
    """
    v, f = trimesh.remesh.subdivide_to_size(np.asarray(vertices, float),
                                            np.asarray(faces, dtype=np.int64),
                                            max_edge=max_radius, max_iter=30)
    triangles = v[f]  # (F, 3, 3)
    centroids = triangles.mean(axis=1)
    chosen = [int(np.argmin(np.linalg.norm(centroids - centroids.mean(axis=0), axis=1)))]
    nearest = np.linalg.norm(centroids - centroids[chosen[0]], axis=1)
    owner = np.zeros(len(centroids), dtype=int)
    while True:
        centres = centroids[chosen]
        reach = np.linalg.norm(triangles - centres[owner][:, None, :], axis=2).max(axis=1)
        radii = np.zeros(len(chosen))
        np.maximum.at(radii, owner, reach)
        if radii.max() <= max_radius or len(chosen) >= _MAX_COVER_SPHERES:
            return centres, radii + margin
        candidate = int(np.argmax(nearest))
        chosen.append(candidate)
        distance = np.linalg.norm(centroids - centroids[candidate], axis=1)
        closer = distance < nearest
        owner[closer] = len(chosen) - 1
        nearest = np.minimum(nearest, distance)


def _sharp_edge_points(hull: trimesh.Trimesh, spacing: float) -> np.ndarray:
    """Return points ``spacing`` apart along the hull's edges sharper than 20° (box edges).

    Inscribed spheres reach edges and corners worst; random surface samples seldom fall there.
    """
    sharp = hull.face_adjacency_angles > np.radians(20.0)
    ends = hull.vertices[hull.face_adjacency_edges[sharp]]  # (K, 2, 3)
    if not len(ends):
        return np.zeros((0, 3))
    steps = np.maximum(np.ceil(norms(ends[:, 1] - ends[:, 0]) / spacing).astype(int), 1)
    fractions = np.concatenate([np.arange(k + 1) / k for k in steps])
    starts = np.repeat(ends[:, 0], steps + 1, axis=0)
    return starts + fractions[:, None] * np.repeat(ends[:, 1] - ends[:, 0], steps + 1, axis=0)


def _tangent_candidates(hull: trimesh.Trimesh, samples: int, seed: int):
    """Return candidate centres and radii: spheres tangent inside the hull at sampled points.

    Per point the largest that stays inside, and a half and a quarter of it (for edges).
    """
    normals = hull.face_normals
    offsets = np.einsum('ij,ij->i', normals, hull.vertices[hull.faces[:, 0]])
    points, face = trimesh.sample.sample_surface(hull, samples, seed=seed)
    inward = -normals[face]
    # The sphere tangent at p with centre p + r·inward stays inside every face plane
    # n·x <= b while r (1 - n·normal_p) <= b - n·p.
    slack = offsets[None, :] - points @ normals.T
    cosine = -inward @ normals.T
    with np.errstate(divide='ignore', invalid='ignore'):
        limits = np.where(cosine < 1.0 - 1e-9, slack / (1.0 - cosine), np.inf)
    largest = np.minimum(limits.min(axis=1), 0.5 * float(np.min(hull.extents)))
    scales = np.array([1.0, 0.5, 0.25])
    r = (scales[:, None] * largest[None, :]).reshape(-1)
    centres = np.tile(points, (len(scales), 1)) + np.tile(inward, (len(scales), 1)) * r[:, None]
    return centres, r


def _greedy_cover(centres, radii, targets, tolerance) -> list:
    """Return the candidates a greedy set cover picks to bring every target within tolerance."""
    # |t - c| <= r + tolerance, squared and expanded: matrix products, no (C, T, 3); in
    # chunks of candidates, as a (C, T) float temporary would grow the heap for good.
    covers = np.empty((len(centres), len(targets)), dtype=bool)
    target_squares = np.square(targets).sum(axis=1)[None, :]
    for begin in range(0, len(centres), 256):
        chunk = slice(begin, begin + 256)
        squared = target_squares - 2.0 * centres[chunk] @ targets.T + \
            np.square(centres[chunk]).sum(axis=1)[:, None]
        covers[chunk] = squared <= np.square(radii[chunk] + tolerance)[:, None]
    counts = covers.sum(axis=1)
    uncovered = np.ones(len(targets), dtype=bool)
    chosen = []
    while uncovered.any() and counts.max() > 0:
        best = int(np.argmax(counts))
        chosen.append(best)
        newly = covers[best] & uncovered
        counts -= covers[:, newly].sum(axis=1)
        uncovered &= ~newly
    return chosen


def fitted_spheres(vertices: np.ndarray, faces: np.ndarray, tolerance: float,
                   samples: int = 1000, seed: int = 0) -> Tuple[np.ndarray, np.ndarray, float]:
    """Return few spheres inside a convex shape whose union reaches within ``tolerance`` of it.

    Candidates are spheres tangent to the surface from inside at sampled surface points; a
    greedy set cover picks candidates until every sample (and every vertex and sharp edge)
    is within the tolerance of a chosen sphere. The union lies inside the shape, so a
    distance measured on the spheres is never less than the shape's, and at most about the
    deviation more (CHOMP's and cuRobo's robot model, fitted here at load time).

    Returns:
        centres (S, 3), radii (S,), and the deviation [m]: how far a point of the surface
        lies outside the union, at most, over a second, denser sample set (about the
        tolerance). Between samples the surface may lie a little farther out: the search's
        checks may err by that much, and every returned path is verified on exact shapes.
    """
    hull = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces, dtype=np.int64),
                           process=True).convex_hull
    targets, _ = trimesh.sample.sample_surface(hull, samples, seed=seed)
    targets = np.vstack([targets, hull.vertices, _sharp_edge_points(hull, tolerance)])
    centres, radii = _tangent_candidates(hull, samples, seed + 1)
    chosen = _greedy_cover(centres, radii, targets, tolerance)
    centres, radii = centres[chosen], radii[chosen]
    check, _ = trimesh.sample.sample_surface(hull, 4 * samples, seed=seed + 2)
    check = np.vstack([check, hull.vertices, _sharp_edge_points(hull, 0.25 * tolerance)])
    outside = (norms(check[:, None, :] - centres[None]) - radii[None]).min(axis=1)
    return centres, radii, max(float(outside.max()), 0.0)
