# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Signed distances: analytic shapes in numpy, and one rule for every FCL pair.

Every pair query (element-obstacle, element-element, point-obstacle) goes through
``nearest_points``, ``separation`` or ``touches``: spheres are analytic; a mesh link is
checked on its convex hull first and, where the hull touches or nearly
(``MESH_SEARCH_MARGIN``), the exact mesh decides; box pairs get their nearest points polished.
"""

import math
from typing import Callable, NamedTuple, Optional

import fcl
import numpy as np

# Where a mesh link's convex hull touches, the search's checks ask the exact mesh and count
# it as contact closer than this [m]: a margin over the verification's refusal distance, so
# search paths can be verified. Hull distances under it are replaced by the mesh's.
MESH_SEARCH_MARGIN = 1e-3


class PairSide(NamedTuple):
    """One side of a pair query: the FCL object checked and what the shortcuts need."""

    checked: fcl.CollisionObject  # posed: a convex hull, or the exact shape
    exact: Callable[[], fcl.CollisionObject]  # the exact shape, posed when first asked
    is_mesh_hull: bool  # True when ``checked`` is a mesh's hull: the mesh decides contact
    sphere: Optional[tuple] = None  # (centre (3,), radius) of a sphere shape
    box: Optional[tuple] = None  # (T_world_box (4, 4), half extents (3,)) of a box shape


def _mesh_decides(hull_distance: float, a: PairSide, b: PairSide) -> bool:
    """Return True when the exact meshes must decide: a hull touches or nearly."""
    return hull_distance <= MESH_SEARCH_MARGIN and (a.is_mesh_hull or b.is_mesh_hull)


def _fcl_distance(a: fcl.CollisionObject, b: fcl.CollisionObject) -> float:
    return fcl.distance(a, b, fcl.DistanceRequest(), fcl.DistanceResult())


def nearest_points(a: PairSide, b: PairSide, b_is_mesh: bool = False):
    """Return the signed distance and nearest points (a's, b's) of a pair, and penetration.

    ``b_is_mesh``: b is an exact mesh obstacle (FCL's nearest points need it first).
    """
    if a.sphere is not None and b.sphere is not None:
        return sphere_sphere(*a.sphere, *b.sphere)
    result = signed_distance(a.checked, b.checked, b_is_mesh)
    if _mesh_decides(result[0], a, b):
        on_mesh = signed_distance(a.exact(), b.exact(), b_is_mesh)
        if on_mesh[0] > max(result[0], 0.0):  # the hull (nearly) touches, the mesh does not
            return on_mesh
    if result[0] > 0.0 and a.box is not None and b.box is not None:
        return (*refine_box_box(*a.box, *b.box, result[1], result[2]), False)
    return result


def separation(a: PairSide, b: PairSide) -> float:
    """Return the distance of a pair (<= 0 in contact), without nearest points.

    FCL's may be a few per cent high (see signed_distance).
    """
    if a.sphere is not None and b.sphere is not None:
        return sphere_sphere(*a.sphere, *b.sphere)[0]
    distance = _fcl_distance(a.checked, b.checked)
    if _mesh_decides(distance, a, b):
        distance = _fcl_distance(a.exact(), b.exact())
    return distance


def touches(a: PairSide, b: PairSide) -> bool:
    """Return True when a pair is in contact (a mesh's hull: its mesh within the margin)."""
    if not fcl.collide(a.checked, b.checked, fcl.CollisionRequest(), fcl.CollisionResult()):
        return False
    return not (a.is_mesh_hull or b.is_mesh_hull) or \
        _fcl_distance(a.exact(), b.exact()) <= MESH_SEARCH_MARGIN


def signed_distance(a: fcl.CollisionObject, b: fcl.CollisionObject, b_is_mesh: bool = False):
    """Return the distance and nearest points (world, a's then b's), negative in contact.

    The unsigned query comes first: python-fcl's signed query is wrong for separated
    point-like shapes (it reports a box corner instead of the face). With a mesh second, FCL
    returns the nearest points swapped, so a mesh is always passed first. FCL's GJK can stop
    early and overestimate separated distances by a few per cent: callers that need a safe
    bound scale it.
    """
    if b_is_mesh:
        distance, p_b, p_a, penetrating = signed_distance(b, a)
        return distance, p_a, p_b, penetrating
    request = fcl.DistanceRequest(enable_nearest_points=True)
    result = fcl.DistanceResult()
    distance = fcl.distance(a, b, request, result)
    if distance > 0.0:
        points = result.nearest_points
        return distance, np.array(points[0]), np.array(points[1]), False
    request = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
    result = fcl.DistanceResult()
    distance = fcl.distance(a, b, request, result)
    points = result.nearest_points
    if distance < 0.0 and distance != -1.0:
        # Signed distance from GJK/EPA (convex shapes): a real penetration depth.
        return distance, np.array(points[0]), np.array(points[1]), True
    # Meshes report -1 (or 0) in contact: get a contact and its depth from collide.
    request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
    result = fcl.CollisionResult()
    fcl.collide(a, b, request, result)
    if result.contacts:
        contact = result.contacts[0]
        depth = float(contact.penetration_depth)
        depth = depth if math.isfinite(depth) and depth > 1e-12 else 1e-9
        pos = np.array(contact.pos)
        return -depth, pos, pos, True
    return -1e-9, np.array(points[0]), np.array(points[1]), True


def sphere_sphere(centre_a, radius_a, centre_b, radius_b):
    """Return the analytic distance and nearest points of two spheres, and penetration.

    FCL hangs on spheres with equal centres.
    """
    offset = centre_a - centre_b
    norm = float(np.linalg.norm(offset))
    direction = offset / norm if norm > 1e-12 else np.array([0.0, 0.0, 1.0])
    distance = norm - radius_a - radius_b
    return (distance, centre_a - radius_a * direction, centre_b + radius_b * direction,
            distance <= 0.0)


def _closest_on_box(T: np.ndarray, half: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Return the point of a solid box (pose T, half extents) nearest to ``point``."""
    local = T[:3, :3].T @ (point - T[:3, 3])
    return T[:3, :3] @ np.clip(local, -half, half) + T[:3, 3]


def refine_box_box(T_a, half_a, T_b, half_b, p_a, p_b):
    """Return FCL's nearest points of two separated boxes, polished by alternating projections.

    FCL's GJK stops early on boxes with parallel faces; projecting each point onto the other
    box in turn converges to the true nearest pair of two convex sets, from below FCL's.
    """
    for _ in range(50):
        new_a = _closest_on_box(T_a, half_a, p_b)
        new_b = _closest_on_box(T_b, half_b, new_a)
        moved = float(np.abs(new_a - p_a).max() + np.abs(new_b - p_b).max())
        p_a, p_b = new_a, new_b
        if moved < 1e-12:
            break
    return float(np.linalg.norm(p_a - p_b)), p_a, p_b


def away(p_robot: np.ndarray, p_other: np.ndarray, fallback_origin: np.ndarray) -> np.ndarray:
    """Return ∇ρ: the unit vector from the obstacle point toward the robot point.

    In contact both points coincide; the direction from the obstacle point toward the link
    origin is then the best guess of "out".
    """
    direction = p_robot - p_other
    norm = np.linalg.norm(direction)
    if norm < 1e-9:
        direction = fallback_origin - p_other
        norm = np.linalg.norm(direction)
        if norm < 1e-9:
            return np.array([0.0, 0.0, 1.0])
    return direction / norm


def frame_arrays(R: np.ndarray, t: np.ndarray):
    """Return (3, 3B) and (B, 3) arrays: ``(p @ A).reshape(-1, B, 3) - b`` is p in each frame.

    One matrix product then transforms all points into all obstacle frames.
    """
    return R.transpose(1, 0, 2).reshape(3, -1), np.einsum('bk,bkj->bj', t, R)


def signed_distances_to_obstacles(points: np.ndarray, shapes) -> np.ndarray:
    """Return the signed distances (M, O) from points (M, 3) to analytic obstacle shapes.

    ``shapes`` is the tuple built by ``broad_phase.analytic_shapes``: boxes and cylinders in
    their frames, spheres, and mesh obstacles as their bounding spheres (a lower bound).
    """
    count, boxes, cylinders, spheres = shapes
    out = np.empty((len(points), count))
    if len(boxes[0]):
        index, A, b, half = boxes
        q = np.abs((points @ A).reshape(len(points), -1, 3) - b) - half
        # Component-wise: numpy reductions over a length-3 axis are slow.
        qx, qy, qz = q[..., 0], q[..., 1], q[..., 2]
        outside = np.sqrt(np.square(np.maximum(qx, 0.0)) + np.square(np.maximum(qy, 0.0))
                          + np.square(np.maximum(qz, 0.0)))
        out[:, index] = outside + np.minimum(np.maximum(np.maximum(qx, qy), qz), 0.0)
    if len(cylinders[0]):
        index, A, b, radius, half = cylinders
        local = (points @ A).reshape(len(points), -1, 3) - b
        radial = np.hypot(local[..., 0], local[..., 1]) - radius
        axial = np.abs(local[..., 2]) - half
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        out[:, index] = outside + np.minimum(np.maximum(radial, axial), 0.0)
    if len(spheres[0]):
        index, centre, radius = spheres
        diff = points[:, None, :] - centre[None]
        out[:, index] = np.sqrt(np.square(diff[..., 0]) + np.square(diff[..., 1])
                                + np.square(diff[..., 2])) - radius
    return out
