# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Nearest points of links and obstacles: the repulsion's inputs, measured with FCL."""

from typing import Dict, List, NamedTuple, Tuple, TYPE_CHECKING

import numpy as np

from .distances import away, nearest_points
from .levers import DistanceMemo
from .sphere_sets import norms

if TYPE_CHECKING:  # the world builds its proximity queries
    from .world import CollisionWorld


class Proximity(NamedTuple):
    """The nearest points of one link and one obstacle (or another link)."""

    link: int  # index into RobotModel.link_names
    other: int  # obstacle index, or the other link's index for self-proximity
    distance: float  # [m]; negative when penetrating (depth where FCL gives one)
    p_world_link: np.ndarray  # (3,) nearest point on the link
    p_world_other: np.ndarray  # (3,) nearest point on the obstacle / other link
    penetrating: bool


class SphereProximities(NamedTuple):
    """Nearest points of links and obstacles (or other links), one row per pair, as arrays."""

    link: np.ndarray  # (P,) indices into RobotModel.link_names
    other: np.ndarray  # (P,) obstacle indices, or the other links' for self-proximity
    distance: np.ndarray  # (P,) [m]; <= 0 in contact
    p_world_link: np.ndarray  # (P, 3) nearest points on the links
    p_world_other: np.ndarray  # (P, 3) nearest points on the obstacles / other links
    direction: np.ndarray  # (P, 3) ∇ρ: unit vectors from the other point toward the link's


EMPTY_INDICES = np.zeros(0, dtype=np.int64)
EMPTY_INDICES.flags.writeable = False
NO_PROXIMITIES = SphereProximities(EMPTY_INDICES, EMPTY_INDICES, np.zeros(0), np.zeros((0, 3)),
                                   np.zeros((0, 3)), np.zeros((0, 3)))


class ProximityQueries:
    """A world's link-obstacle and point-obstacle proximities (FCL, convex hulls)."""

    def __init__(self, world: 'CollisionWorld'):
        """Prepare the distance memo of every element-obstacle pair."""
        self.world = world
        self.robot = world.robot
        self.broad_phase = world.broad_phase
        active = self.broad_phase.active
        # Element-obstacle distances, flat index element * len(active) + column.
        self._memo = DistanceMemo(np.repeat(self.robot.element_levers.T, len(active), axis=0))

    def obstacle_proximities(self, q: np.ndarray, cutoff: np.ndarray) -> List[Proximity]:
        """Return the nearest points of every link to every obstacle within ``cutoff`` of it.

        Args:
            q: planned configuration (n,).
            cutoff: per obstacle, the distance beyond which it is of no interest (O,) [m]
                (that obstacle's influence distance ρ0).

        Returns:
            One Proximity per (link, obstacle) pair closer than the obstacle's cutoff, from
            the links' convex hulls; a link's nearest element stands for the link.
        """
        active = self.broad_phase.active
        if not len(active):
            return []
        self.robot.pose(q)
        q = np.asarray(q, float)
        cutoff = np.asarray(cutoff, float)
        # Without the cover spheres: at one configuration FCL on the few pairs the exact
        # obstacle shapes leave within ρ0 costs less than the cover stage.
        widest = float(cutoff[active].max())
        elements, columns, bounds = self.broad_phase.posed_near_bounds(
            np.full(len(self.robot.element_links), widest), widest, covers=False)
        # No joint moves the fixed elements: their force would add no torque.
        within = (bounds < cutoff[active][columns]) & self.broad_phase.covers.moves[elements]
        elements, columns = elements[within], columns[within]
        entries = elements * len(active) + columns
        near = ~self._memo.beyond(q, entries, cutoff[active][columns])
        best: Dict[Tuple[int, int], Proximity] = {}
        for e, o, entry in zip(elements[near].tolist(), active[columns[near]].tolist(),
                               entries[near].tolist()):
            link = self.robot.elements[e].link
            distance, p_link, p_other, penetrating = self.world.element_obstacle_nearest(e, o)
            self._memo.store(q, entry, distance)
            if distance >= cutoff[o]:
                continue
            key = (link, o)
            if key not in best or distance < best[key].distance:
                best[key] = Proximity(link, o, distance, p_link, p_other, penetrating)
        return list(best.values())

    def mesh_obstacle_proximities(self, cutoff: np.ndarray) -> Tuple[SphereProximities, bool]:
        """Return the mesh obstacles' nearest points (FCL, hulls) at the posed configuration.

        The fitted spheres have no analytic distance to a mesh: per (link, mesh obstacle)
        within the obstacle's ``cutoff`` (O,), FCL's nearest points; and whether one touches.
        """
        broad = self.broad_phase
        if not broad.active_mesh.any():
            return NO_PROXIMITIES, False
        robot = self.robot
        centres = robot.element_sphere_centres(robot.link_poses)
        mesh_columns = np.nonzero(broad.active_mesh)[0]
        bounds = (norms(centres[:, None, :] - broad.active_centres[mesh_columns][None])
                  - robot.element_radii[:, None] - broad.active_radii[mesh_columns][None, :])
        bounds[broad.fixed_elements] = np.inf
        best: Dict[Tuple[int, int], Tuple] = {}
        touching = False
        for e, column in zip(*(index.tolist() for index in np.nonzero(
                bounds < cutoff[broad.active[mesh_columns]][None, :]))):
            o = int(broad.active[mesh_columns[column]])
            distance, p_link, p_other, _ = self.world.element_obstacle_nearest(e, o)
            touching = touching or distance <= 0.0
            key = (robot.elements[e].link, o)
            if distance < cutoff[o] and (key not in best or distance < best[key][2]):
                best[key] = (key[0], o, distance, p_link, p_other,
                             away(p_link, p_other, robot.link_poses[key[0], :3, 3]))
        if not best:
            return NO_PROXIMITIES, touching
        return SphereProximities(*(np.array(column) for column in zip(*best.values()))), \
            touching

    def point_proximities(self, p_world: np.ndarray, cutoff: np.ndarray,
                          meshes_only: bool = False):
        """Return obstacles within ``cutoff`` (O,) of a point: (distance, nearest point, index).

        ``meshes_only``: only the mesh obstacles (the compiled field measures the others).
        """
        broad = self.broad_phase
        if not len(broad.active):
            return []
        cutoff = np.asarray(cutoff, float)
        gap = norms(broad.active_centres - p_world) - broad.active_radii
        near = gap < cutoff[broad.active]
        if meshes_only:
            near &= broad.active_mesh
        point = self.world.point_side(np.asarray(p_world, float))
        out = []
        for o in broad.active[np.nonzero(near)[0]].tolist():
            distance, _, p_other, _ = nearest_points(
                point, self.world.obstacle_sides[o],
                b_is_mesh=self.world.obstacles[o].kind == 'mesh')
            if distance < cutoff[o]:
                out.append((distance, p_other, o))
        return out
