# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Checks of straight joint-space motions and paths: the search's, and the verification's.

The search (descent connects, walks, tree edges, shortcuts) checks configurations a coarse
step of robot-point motion apart on the links' convex hulls: fast. Every returned path is then
verified on the exact meshes by conservative advancement (``advancement``), so that no contact
hides between two checks.
"""

import math
from typing import Callable, List, Tuple

import numpy as np

from ..collision.world import CollisionWorld
from ..execution.timing import polyline_projection
from ..params import PlannerParameters
from .advancement import MotionVerifier

# Resolution of the motion checks of the search [m]: coarse and fast, since every returned
# path is then verified at collision_resolution.
SEARCH_RESOLUTION = 0.03
# The clearance's batched distance bounds are refined below this [m]: farther, a chord's
# cheap bound already clears the closest approach of any motion worth reporting.
CLEARANCE_REFINE = 0.1
# Robot-point travel of the pieces the clearance first bounds [m]: a few collision
# resolutions, so that only the pieces near the closest approach need refining.
CLEARANCE_PIECE = 0.04
# Off the verified path the executed motion keeps shortcut_clearance, or, where the path
# itself passes closer at the corners it blends, this share of their clearance: a corner the
# path takes close to an obstacle can still be blended.
EXECUTED_CLEARANCE_SHARE = 0.5


class MotionChecker:
    """The motion and path checks of one robot among one set of obstacles."""

    def __init__(self, world: CollisionWorld, params: PlannerParameters):
        """Keep the world and parameters, and bound each joint's lever arm."""
        self.world = world
        self.model = world.model
        self.params = params
        # Per joint, the farthest any robot point lies from its axis [m].
        self.lever_arms = np.maximum(world.robot.link_levers.max(axis=1), 1e-3)
        self.verifier = MotionVerifier(world)

    @property
    def search_resolution(self) -> float:
        """Return the robot-point motion between the search's checked configurations [m]."""
        return max(self.params.collision_resolution, SEARCH_RESOLUTION)

    def _travel(self, q_a: np.ndarray, q_b: np.ndarray) -> Tuple[np.ndarray, float]:
        """Return q_b - q_a and a bound of any robot point's travel along it [m]."""
        delta = np.asarray(q_b, float) - np.asarray(q_a, float)
        return delta, float(np.abs(delta) @ self.lever_arms)

    def search_motion_valid(self, q_a: np.ndarray, q_b: np.ndarray, resolution: float,
                            padding: float = 0.0) -> bool:
        """Return True when the search finds the motion q_a → q_b free (q_a not checked).

        Configurations at most ``resolution`` of robot-point motion apart (bounded through
        the lever arms) are checked on the convex hulls, in bisection order, in one compiled
        pass screened on the fitted spheres (``CollisionWorld.first_collision``). Closer than
        ``padding`` [m] to an obstacle counts as contact. Certifying the whole segment from
        the distances at q_a first, as the verification does, costs more than this pass.
        """
        delta, total = self._travel(q_a, q_b)
        steps = max(1, int(math.ceil(total / resolution)))
        configurations = q_a + np.outer(np.array(bisection_order(steps)) / steps, delta)
        return self.world.first_collision(configurations, exact=False, padding=padding) < 0

    def shortcut_motion_valid(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        """Return the search's verdict on a shortcut move, ``shortcut_clearance`` kept.

        Shortcuts, detours and the direct motion to the goal use it alike.
        """
        return self.search_motion_valid(q_a, q_b, self.search_resolution,
                                        padding=self.params.shortcut_clearance)

    def verified_motion_valid(self, q_a: np.ndarray, q_b: np.ndarray,
                              resolution: float) -> bool:
        """Return True when conservative advancement proves q_a → q_b free of contact.

        How returned paths are verified (``MotionVerifier.motion_valid``); ``resolution`` is
        the robot-point step where the convex hulls touch and the exact meshes decide.
        """
        delta, total = self._travel(q_a, q_b)
        return self.verifier.motion_valid(q_a, delta, total, resolution)

    def path_valid(self, path: np.ndarray, first: int = 0) -> Tuple[bool, int]:
        """Check a path exactly at ``collision_resolution``; return (valid, first bad segment).

        ``first``: segments before it are known valid (checked before) and are skipped.
        """
        resolution = self.params.collision_resolution
        model = self.model
        for i in range(first, len(path)):
            q = path[i]
            if not model.within_limits(q) or self.world.in_collision(q, exact=True):
                return False, max(i - 1, 0)
        for i in range(first, len(path) - 1):
            if not self.verified_motion_valid(path[i], path[i + 1], resolution):
                return False, i
        return True, -1

    def path_clearance(self, path: np.ndarray) -> float:
        """Return the smallest robot-obstacle distance over the path's configurations [m].

        Measured on the links' convex hulls, which contain the exact meshes: a lower bound of
        the exact clearance (equal to it for convex link meshes such as the Panda's).
        """
        if not len(self.world.obstacles):
            return float('inf')
        return self.world.clearance(np.asarray(path), exact=False)

    def executed_check(self, path: np.ndarray) -> Callable[[np.ndarray], int]:
        """Return the check of executed motion along a verified path (``first_unsafe_executed``).

        It takes stretches of motion that leave ``path`` after their first row and rejoin it
        at their last (the blends, ``execution.timing.smooth_trajectory``); the clearance a
        stretch keeps is ``shortcut_clearance``, or ``EXECUTED_CLEARANCE_SHARE`` of the
        clearance of the corners it blends where that is less.
        """
        path = np.asarray(path, float)
        keep = self.params.shortcut_clearance
        corners = np.full(len(path), keep)
        if keep > 0.0:
            for k in range(1, len(path) - 1):
                clearance = self.world.clearance(path[k], exact=False,
                                                 cutoff=keep / EXECUTED_CLEARANCE_SHARE)
                corners[k] = min(keep, EXECUTED_CLEARANCE_SHARE * max(clearance, 0.0))

        def check(configurations: np.ndarray) -> int:
            Q = np.asarray(configurations, float)
            first, last = polyline_projection(Q[[0, -1]], path)[1]
            blended = corners[first + 1:last + 1]
            return self.first_unsafe_executed(Q, float(blended.min(initial=keep)))
        return check

    def first_unsafe_executed(self, configurations: np.ndarray, keep: float) -> int:
        """Return the first sample of the executed motion that is refused, or -1.

        The motion off the verified path (the blends) keeps ``keep`` [m] (on the convex
        hulls, at the samples), and the straight moves between samples are verified as
        returned paths are (``first_unverified``).
        """
        Q = np.asarray(configurations, float)
        padded = self.world.first_collision(Q[1:], exact=False, padding=keep)
        verified = self.first_unverified(Q if padded < 0 else Q[:padded + 2])
        return verified if padded < 0 or 0 <= verified <= padded else padded + 1

    def first_unverified(self, configurations: np.ndarray) -> int:
        """Return the first of consecutive configurations the verification refuses, or -1.

        Row 0 is taken as verified; row i is refused when it leaves the joint limits or when
        the straight motion to it from row i - 1 is not proven free: conservative advancement
        along the whole polyline (``MotionVerifier.first_unproven``), as rigorous as
        ``verified_motion_valid`` on each pair and far cheaper, since one check certifies
        every row its clearance covers. The executed spline, sampled densely, is checked so.
        """
        Q = np.asarray(configurations, float)
        model = self.model
        inside = np.all((Q >= model.lower_limits) & (Q <= model.upper_limits), axis=1)
        outside = np.flatnonzero(~inside[1:]) + 1
        end = int(outside[0]) if len(outside) else len(Q)
        bad = self.verifier.first_unproven(Q[:end], self.lever_arms,
                                           self.params.collision_resolution)
        if bad >= 0:
            return bad
        return end if len(outside) else -1

    def motion_clearance(self, configurations: np.ndarray) -> float:
        """Return a lower bound of the clearance along straight motions between rows [m].

        On the convex hulls, which contain the exact meshes. Along a piece of consecutive
        chords on which no robot point travels more than τ, a point that travelled t from
        the piece's first row lies within t of it and τ - t of its last, so the mean of the
        ends' distance bounds (cheap, batched: ``CollisionWorld.batch_contact_bounds``)
        less τ/2 bounds the piece. The pieces whose bound falls below the best measured so far are
        refined until no robot point travels more than ``collision_resolution`` between two
        rows, and measured: the smallest distance at those rows, less half the resolution,
        bounds them. Only the pieces near the closest approach are refined, and the bound
        is never below the one of refining every chord.
        """
        if not len(self.world.obstacles):
            return float('inf')
        Q = np.asarray(configurations, float).reshape(-1, self.model.dof)
        world = self.world
        if len(Q) == 1:
            return world.clearance(Q, exact=False)
        resolution = self.params.collision_resolution
        deltas = np.diff(Q, axis=0)
        travel = np.abs(deltas) @ self.lever_arms  # per chord [m]
        along = np.concatenate(([0.0], np.cumsum(travel)))
        # Pieces of consecutive chords, each of at most CLEARANCE_PIECE of travel (or one).
        ends = np.flatnonzero(np.diff(np.floor(along / CLEARANCE_PIECE)) > 0) + 1
        ends = np.unique(np.concatenate(([0], ends, [len(Q) - 1])))
        gaps, _ = world.batch_contact_bounds(self.model.link_pose_batch(Q[ends]),
                                             CLEARANCE_REFINE)
        if not gaps.shape[2]:
            return float('inf')  # no obstacle within the robot's reach
        bounds = gaps.reshape(len(ends), -1).min(axis=1)
        piece = 0.5 * (bounds[:-1] + bounds[1:] - np.diff(along[ends]))
        refined = np.zeros(len(piece), dtype=bool)
        best = float('inf')
        # The lowest pieces first; then every piece whose bound is below the best measured.
        target = float(piece.min()) + resolution
        while True:
            todo = np.flatnonzero(~refined & (piece < target))
            if not len(todo):
                break
            rows = []
            for j in (j for p in todo.tolist() for j in range(ends[p], ends[p + 1])):
                steps = max(1, int(math.ceil(travel[j] / resolution)))
                rows.append(Q[j] + np.outer(np.arange(steps + 1) / steps, deltas[j]))
            best = min(best, world.clearance(np.vstack(rows), exact=False) - 0.5 * resolution)
            refined[todo] = True
            target = best
        return min(best, float(piece[~refined].min(initial=np.inf)))


def bisection_order(steps: int) -> List[int]:
    """Return 1..steps with the end first, then midpoints of ever finer halvings."""
    order, seen = [steps], {steps, 0}
    stride = steps
    while stride > 1:
        stride = max(1, stride // 2)
        for k in range(stride, steps, stride):
            if k not in seen:
                seen.add(k)
                order.append(k)
    order.extend(k for k in range(1, steps) if k not in seen)
    return order
