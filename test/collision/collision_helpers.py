# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Fixtures and reference computations shared by the collision tests."""

import fcl
import numpy as np
import trimesh

from workspace_pf_planner import kernels
from workspace_pf_planner.collision.distances import MESH_SEARCH_MARGIN
from workspace_pf_planner.collision.proximity import EMPTY_INDICES, NO_PROXIMITIES
from workspace_pf_planner.collision.proximity import SphereProximities
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix


def box(name, position, size, orientation=(0, 0, 0, 1)):
    """Return a box obstacle at a position and x, y, z, w orientation."""
    return Obstacle(name, 'box', pose_matrix(position, orientation), size=tuple(size))


def cube_mesh_obstacle(tmp_path, position):
    """Return a mesh obstacle 'm': a 0.2 m cube written as STL, centred at ``position``."""
    path = str(tmp_path / 'cube.stl')
    trimesh.creation.box((0.2, 0.2, 0.2)).export(path)
    return Obstacle('m', 'mesh', pose_matrix(position), mesh_path=path)


def by_link(world, q, cutoff):
    """Return the world's obstacle proximities at q by link name."""
    model = world.model
    return {model.link_names[p.link]: p for p in world.obstacle_proximities(
        q, np.full(len(world.obstacles), cutoff))}


def panda_scene_world(panda_geometry):
    """Return the Panda among a table, a post and a shelf (config/panda_scene.yaml's layout)."""
    return CollisionWorld(panda_geometry, [
        box('table', (0.5, 0.0, -0.08), (1.2, 1.2, 0.04)),
        box('post', (0.6, 0.0, 0.2), (0.1, 0.1, 0.5)),
        box('shelf', (0.45, 0.0, 0.75), (0.3, 0.3, 0.02))])


def fcl_collides(world, q, exact=True):
    """Return the verdict of FCL on every element-obstacle pair and every checked pair at q.

    Exact meshes, or (``exact`` False, the search's check) convex hulls, where a mesh
    link's touching hull counts only if its mesh comes within MESH_SEARCH_MARGIN.
    """
    robot = world.robot
    robot.pose(q)
    request = fcl.CollisionRequest()

    def collide(a, b, mesh):
        if not fcl.collide(robot.shape(a, exact), b(exact), request, fcl.CollisionResult()):
            return False
        return exact or not mesh or fcl.distance(
            robot.shape(a, True), b(True), fcl.DistanceRequest(), fcl.DistanceResult()) <= \
            MESH_SEARCH_MARGIN

    return any(collide(e, lambda _, o=o: world.obstacle_objects[o], robot.is_mesh[e])
               for e in range(len(robot.element_links)) for o in world.active_obstacles) or \
        any(collide(i, lambda x, j=j: robot.shape(j, x), robot.is_mesh[i] or robot.is_mesh[j])
            for i, j in zip(*robot.self_element_pairs))


def descent_proximities(world, q, cutoff, self_cutoff):
    """Return what the descent measures at q on the fitted spheres, from public calls.

    The (link, obstacle) pairs within each obstacle's cutoff, the checked link pairs within
    ``self_cutoff`` (``other`` is the second link), and whether the robot touches (FCL
    decides the pairs the spheres cannot clear), as the compiled descent sees them.
    """
    robot = world.robot
    T_links = robot.pose(q)
    links = len(world.model.link_names)
    spheres = world.kernel_spheres
    near, elements, columns, touching = NO_PROXIMITIES, EMPTY_INDICES, EMPTY_INDICES, False
    active = world.active_obstacles
    if len(active):
        cutoff = np.asarray(cutoff, float)
        *found, elements, columns = kernels.sphere_obstacle_proximities(
            T_links, spheres, world.kernel_obstacles, world.broad_phase.grid, cutoff[active])
        found[1] = active[found[1]]
        near = SphereProximities(*found)
        meshes, touching = world.mesh_obstacle_proximities(cutoff)
        if len(meshes.link):
            near = SphereProximities(*(np.concatenate([x, y]) for x, y in zip(near, meshes)))
    own, self_touching = NO_PROXIMITIES, EMPTY_INDICES
    if robot.self_collision:
        *found, self_touching = kernels.sphere_self_proximities(
            T_links, spheres, True, float(self_cutoff), links)
        own = SphereProximities(*found)
    touching = touching or world.sphere_contact(q, elements, columns, self_touching)
    return near, own, touching
