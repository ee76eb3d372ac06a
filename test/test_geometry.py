# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of geometry: FCL distances, nearest points, penetration, checks, SRDF pairs."""

import fcl
import numpy as np
import pytest
import trimesh

from conftest import one_mesh_link_urdf, PANDA_READY
from workspace_pf_planner import geometry as geometry_module
from workspace_pf_planner.exceptions import InputError, ResourceError
from workspace_pf_planner.geometry import (
    CollisionWorld, MESH_SEARCH_MARGIN, Obstacle, parse_srdf_disabled_pairs, pose_matrix,
    RobotGeometry)
from workspace_pf_planner.robot_model import RobotModel


@pytest.fixture(scope='module')
def two_link_geometry(two_link_model):
    """Build the two-link arm's collision geometry once."""
    return RobotGeometry(two_link_model)


@pytest.fixture(scope='module')
def panda_geometry(panda_model):
    """Build the Panda's collision geometry once."""
    return RobotGeometry(panda_model)


def _box(name, position, size, orientation=(0, 0, 0, 1)):
    return Obstacle(name, 'box', pose_matrix(position, orientation), size=tuple(size))


def _cube_mesh_obstacle(tmp_path, position):
    """A mesh obstacle 'm': a 0.2 m cube written as STL, centred at ``position``."""
    path = str(tmp_path / 'cube.stl')
    trimesh.creation.box((0.2, 0.2, 0.2)).export(path)
    return Obstacle('m', 'mesh', pose_matrix(position), mesh_path=path)


def _by_link(world, q, cutoff):
    model = world.model
    return {model.link_names[p.link]: p for p in world.obstacle_proximities(
        q, np.full(len(world.obstacles), cutoff))}


# --- distances and nearest points ----------------------------------------------------------

def test_box_obstacle_distance_and_nearest_points(two_link_geometry):
    """Show link1's distance and nearest points to a box beside it are the analytic ones."""
    # At q = 0 link1 spans x [0, 1], |y|, |z| <= 0.05; the box spans x, y [0.4, 0.6].
    world = CollisionWorld(two_link_geometry, [_box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2))])
    prox = _by_link(world, np.zeros(2), 1.0)['link1']
    assert prox.distance == pytest.approx(0.35, abs=1e-6)
    assert not prox.penetrating
    assert prox.p_world_link[1] == pytest.approx(0.05, abs=1e-6)
    assert prox.p_world_other[1] == pytest.approx(0.4, abs=1e-6)
    assert 0.4 - 1e-6 <= prox.p_world_link[0] <= 0.6 + 1e-6
    np.testing.assert_allclose(prox.p_world_other[[0, 2]], prox.p_world_link[[0, 2]],
                               atol=1e-6)
    assert world.clearance(np.zeros(2)) == pytest.approx(0.35, abs=1e-6)


def test_box_distance_across_a_corner_is_exact(two_link_geometry):
    """Show a box-to-box distance across a corner is the true one, never an overestimate."""
    # link2 at q = 0 spans x [1, 2], |y|, |z| <= 0.04; the box spans x, y [0.4, 0.6],
    # |z| <= 0.1: the gap is dx = 0.4, dy = 0.36, overlapping in z.
    world = CollisionWorld(two_link_geometry, [_box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2))])
    prox = _by_link(world, np.zeros(2), 1.0)['link2']
    expected = float(np.hypot(0.4, 0.36))
    assert prox.distance == pytest.approx(expected, abs=1e-4)
    assert np.linalg.norm(prox.p_world_link - prox.p_world_other) == pytest.approx(
        prox.distance, abs=1e-6)


def test_point_distance_to_box_face(two_link_geometry):
    """Show a point beside a box face is at the face distance, nearest the foot point."""
    world = CollisionWorld(two_link_geometry, [_box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2))])
    ((distance, p_obstacle, index),) = world.point_proximities(np.array([0.5, 0.0, 0.0]),
                                                               np.array([1.0]))
    assert index == 0
    assert distance == pytest.approx(0.4, abs=1e-5)
    np.testing.assert_allclose(p_obstacle, [0.5, 0.4, 0.0], atol=1e-5)


def test_rotated_box_obstacle_distance(two_link_geometry):
    """Show an obstacle's orientation is applied: a box turned 90° about z shows its long side."""
    # A 0.6 x 0.1 x 0.2 box turned by 90°: its long side now runs along y, from y = 0.2.
    c = np.cos(np.pi / 4)
    world = CollisionWorld(two_link_geometry, [
        _box('b', (0.5, 0.5, 0.0), (0.6, 0.1, 0.2), (0.0, 0.0, c, c))])
    prox = _by_link(world, np.zeros(2), 1.0)['link1']
    assert prox.distance == pytest.approx(0.2 - 0.05, abs=1e-6)


def test_mesh_obstacle_nearest_points_are_on_the_right_bodies(two_link_geometry, tmp_path):
    """Show p_world_link lies on the link and p_world_other on a mesh obstacle (not swapped)."""
    world = CollisionWorld(two_link_geometry, [_cube_mesh_obstacle(tmp_path, (0.5, 0.5, 0.0))])
    prox = _by_link(world, np.zeros(2), 1.0)['link1']
    assert prox.distance == pytest.approx(0.35, abs=1e-6)
    assert prox.p_world_link[1] == pytest.approx(0.05, abs=1e-6)
    assert prox.p_world_other[1] == pytest.approx(0.4, abs=1e-6)


# --- contact and penetration ---------------------------------------------------------------

@pytest.mark.parametrize('obstacle, depth', [
    (Obstacle('box', 'box', pose_matrix((0.5, 0.0, 0.0)), size=(0.2, 0.2, 0.2)), 0.15),
    (Obstacle('ball', 'sphere', pose_matrix((0.5, 0.1, 0.0)), radius=0.1), 0.05),
    (Obstacle('can', 'cylinder', pose_matrix((0.5, 0.1, 0.0)), radius=0.1, length=0.5), 0.05),
])
def test_penetration_is_negative_with_its_depth(two_link_geometry, obstacle, depth):
    """Show a link inside a primitive obstacle reports distance -depth, penetrating, colliding."""
    world = CollisionWorld(two_link_geometry, [obstacle])
    prox = _by_link(world, np.zeros(2), 0.3)['link1']
    assert prox.penetrating
    assert prox.distance == pytest.approx(-depth, abs=1e-3)
    assert world.in_collision(np.zeros(2), exact=True)
    assert world.in_collision(np.zeros(2), exact=False)
    assert world.clearance(np.zeros(2)) == pytest.approx(-depth, abs=1e-3)


def test_mesh_obstacle_penetration_is_negative(two_link_geometry, tmp_path):
    """Show a link through a mesh obstacle reports a negative distance, never a silent zero."""
    world = CollisionWorld(two_link_geometry, [_cube_mesh_obstacle(tmp_path, (0.5, 0.0, 0.0))])
    prox = _by_link(world, np.zeros(2), 0.3)['link1']
    assert prox.penetrating
    assert prox.distance < 0.0
    assert world.in_collision(np.zeros(2))
    assert world.clearance(np.zeros(2)) < 0.0


@pytest.mark.parametrize('obstacle', [
    Obstacle('box', 'box', pose_matrix((0.5, 0.0, 0.0)), size=(0.4, 0.4, 0.4)),
    Obstacle('ball', 'sphere', pose_matrix((0.5, 0.0, 0.0)), radius=0.2),
    Obstacle('can', 'cylinder', pose_matrix((0.5, 0.0, 0.0)), radius=0.2, length=0.4),
])
def test_point_inside_obstacle_is_negative(two_link_geometry, obstacle):
    """Show a point 0.1 m deep inside an obstacle reports a negative distance, not zero."""
    world = CollisionWorld(two_link_geometry, [obstacle])
    ((distance, _, _),) = world.point_proximities(np.array([0.5, 0.1, 0.0]), np.array([0.3]))
    assert distance < -0.05


def test_fig_5_5_edge_through_obstacle_between_control_points(two_link_geometry):
    """Show Fig. 5.5: fixed points clear an obstacle that the floating point finds on the edge."""
    # A ball centred on link1's middle, far from the link origins (0, 0), (1, 0), (2, 0).
    world = CollisionWorld(two_link_geometry, [
        Obstacle('ball', 'sphere', pose_matrix((0.5, 0.0, 0.0)), radius=0.1)])
    q = np.zeros(2)
    model = two_link_geometry.model
    for link in ('link1', 'link2', 'tool_link'):
        point = model.point_position(q, link, (0, 0, 0))
        for distance, _, _ in world.point_proximities(point, np.array([2.0])):
            assert distance > 0.3
    prox = _by_link(world, q, 0.3)['link1']
    assert prox.distance <= 0.0
    assert prox.penetrating
    assert world.in_collision(q, exact=True)


def test_obstacles_beyond_cutoff_give_no_proximity(two_link_geometry):
    """Show an obstacle farther than its cutoff produces no proximity, a nearer one does."""
    world = CollisionWorld(two_link_geometry, [
        Obstacle('far', 'sphere', pose_matrix((0.5, 1.0, 0.0)), radius=0.1),
        Obstacle('near', 'sphere', pose_matrix((0.5, -0.3, 0.0)), radius=0.1)])
    q = np.zeros(2)
    found = world.obstacle_proximities(q, np.array([0.3, 0.3]))
    assert {world.obstacle_names[p.other] for p in found} == {'near'}
    assert all(p.distance < 0.3 for p in found)
    assert world.obstacle_proximities(q, np.array([0.1, 0.1])) == []
    per_obstacle = world.obstacle_proximities(q, np.array([1.0, 0.1]))
    assert {world.obstacle_names[p.other] for p in per_obstacle} == {'far'}
    assert world.point_proximities(np.array([0.5, 0.0, 0.0]), np.array([0.1, 0.1])) == []
    assert world.clearance(q, cutoff=0.05) == pytest.approx(0.05)


def test_empty_world_is_free(two_link_geometry):
    """Show a world without obstacles has no proximities and infinite clearance."""
    world = CollisionWorld(two_link_geometry, [])
    assert world.obstacle_proximities(np.zeros(2), np.zeros(0)) == []
    assert world.clearance(np.zeros(2)) == np.inf
    assert not world.in_collision(np.zeros(2))


# --- exact and convex checks ---------------------------------------------------------------

def test_panda_exact_and_convex_checks_agree(panda_geometry):
    """Show exact-mesh and hull checks agree on the Panda, whose collision meshes are convex."""
    world = CollisionWorld(panda_geometry, [
        _box('table', (0.5, 0.0, 0.2), (0.4, 0.8, 0.05)),
        Obstacle('ball', 'sphere', pose_matrix((0.3, 0.3, 0.6)), radius=0.1)])
    rng = np.random.default_rng(0)
    low, high = panda_geometry.model.sampling_bounds()
    outcomes = []
    for _ in range(40):
        q = rng.uniform(low, high)
        exact = world.in_collision(q, exact=True)
        assert exact == world.in_collision(q, exact=False)
        outcomes.append(exact)
    assert any(outcomes) and not all(outcomes)
    assert not world.in_collision(np.array(PANDA_READY))
    assert world.clearance(np.array(PANDA_READY)) > 0.0


def test_concave_link_hull_contact_is_decided_by_the_mesh(tmp_path):
    """Show an obstacle in a concave link's notch touches its hull, and the mesh decides."""
    # A link shaped like a U (three boxes in one mesh), open toward +x: its convex hull
    # covers the notch x in [0.05, 0.2], |y| < 0.05, which the exact mesh leaves empty.
    parts = [trimesh.creation.box((0.05, 0.2, 0.05), trimesh.transformations.translation_matrix(
        (0.025, 0.0, 0.0)))]
    for y in (-0.075, 0.075):
        parts.append(trimesh.creation.box((0.2, 0.05, 0.05),
                                          trimesh.transformations.translation_matrix(
                                              (0.1, y, 0.0))))
    path = str(tmp_path / 'u.stl')
    trimesh.util.concatenate(parts).export(path)
    model = RobotModel.from_urdf_string(one_mesh_link_urdf(path))
    world = CollisionWorld(RobotGeometry(model), [
        Obstacle('peg', 'sphere', pose_matrix((0.13, 0.0, 0.0)), radius=0.02)])
    q = np.zeros(1)
    element = 0
    world.robot.pose(q)
    hull = fcl.distance(world.robot.shape(element, False), world._objects[0],
                        fcl.DistanceRequest(), fcl.DistanceResult())
    assert hull <= 0.0  # the peg is inside the hull
    assert not world.in_collision(q, exact=False)
    assert not world.in_collision(q, exact=True)
    assert world.clearance(q, exact=True) == pytest.approx(0.05 - 0.02, abs=1e-4)
    assert world.clearance(q, exact=False) == pytest.approx(0.05 - 0.02, abs=1e-4)
    # The search's batched check and the verification's distances agree with the mesh.
    assert world.first_collision([q], exact=False) == -1
    assert world.obstacle_distance(element, 0) == pytest.approx(0.03, abs=1e-4)
    # Half a millimetre outside the hull, between the arms' ends, the mesh is 3.4 cm away:
    # hull distances under MESH_SEARCH_MARGIN give way to the mesh's.
    beyond = CollisionWorld(RobotGeometry(model), [
        Obstacle('peg', 'sphere', pose_matrix((0.2205, 0.0, 0.0)), radius=0.02)])
    beyond.robot.pose(q)
    hull = fcl.distance(beyond.robot.shape(element, False), beyond._objects[0],
                        fcl.DistanceRequest(), fcl.DistanceResult())
    assert 0.0 < hull < MESH_SEARCH_MARGIN
    mesh = np.hypot(0.0205, 0.05) - 0.02
    assert beyond.obstacle_distance(element, 0) == pytest.approx(mesh, abs=1e-3)
    assert beyond.clearance(q, exact=False) == pytest.approx(mesh, abs=1e-3)
    # With the peg moved into the U's arm, every check sees the contact.
    touching = CollisionWorld(RobotGeometry(model), [
        Obstacle('peg', 'sphere', pose_matrix((0.13, 0.075, 0.0)), radius=0.03)])
    assert touching.in_collision(q, exact=False) and touching.first_collision([q]) == 0


def test_panda_self_collision_detected(panda_geometry):
    """Show some random Panda configurations collide with themselves, seen without obstacles."""
    world = CollisionWorld(panda_geometry, [])
    rng = np.random.default_rng(0)
    low, high = panda_geometry.model.sampling_bounds()
    colliding = [q for q in rng.uniform(low, high, size=(200, 7))
                 if panda_geometry.self_collides(q, exact=True)]
    assert colliding
    for q in colliding[:5]:
        assert world.in_collision(q)
        assert panda_geometry.self_proximities(q, 0.01)
    assert not world.in_collision(np.array(PANDA_READY))


@pytest.mark.parametrize('kind', ['box', 'cylinder', 'sphere'])
def test_descent_sphere_distances_follow_the_hull_distances(panda_model, panda_geometry, kind):
    """Show the descent's sphere distances lie within the fitted spheres' bounds of FCL's.

    The spheres lie inside each link's convex hull and every hull point lies within the
    element's deviation of them, so per (link, obstacle) and per checked link pair the sphere
    distance d_s and FCL's hull distance d_h satisfy d_h <= d_s <= d_h + deviation (both
    links' for link pairs). Near the obstacles both must find the same pairs within the
    influence distance, up to those bounds.
    """
    shapes = {'box': dict(size=(0.15, 0.15, 0.15)), 'cylinder': dict(radius=0.08, length=0.2),
              'sphere': dict(radius=0.09)}[kind]
    obstacles = [Obstacle(f'o{i}', kind, pose_matrix((0.45 * np.cos(a), 0.45 * np.sin(a),
                                                      0.3 + 0.1 * i), (0.2, 0.1, 0.0, 0.97)),
                          **shapes)
                 for i, a in enumerate(np.linspace(0.0, 2 * np.pi, 6, endpoint=False))]
    world = CollisionWorld(panda_geometry, obstacles)
    robot = panda_geometry
    deviation = {}
    for e, element in enumerate(robot.elements):
        deviation[element.link] = max(deviation.get(element.link, 0.0),
                                      robot.sphere_deviation[e])
    rng = np.random.default_rng(11)
    low, high = panda_model.sampling_bounds()
    cutoff = np.full(len(obstacles), 0.1)
    compared = self_compared = 0
    for _ in range(60):
        q = rng.uniform(low, high)
        near, own, _ = world.descent_proximities(q, cutoff, 0.1)
        exact = {(p.link, p.other): p.distance for p in world.obstacle_proximities(q, cutoff)}
        spheres = dict(zip(zip(near.link.tolist(), near.other.tolist()), near.distance))
        for key in set(exact) | set(spheres):
            d_h, d_s = exact.get(key, 0.1), spheres.get(key, 0.1)
            slack = deviation[key[0]] + 0.03 * abs(d_h) + 1e-6  # FCL's GJK: a few per cent
            # In contact only the sign matters (a sphere's depth is not the link's).
            floor = d_h - 1e-6 if d_h > 1e-9 else -np.inf
            assert floor <= d_s <= max(d_h, 0.0) + slack, (key, d_h, d_s)
            compared += key in exact and key in spheres
        exact_self = {(p.link, p.other): p.distance for p in robot.self_proximities(q, 0.1)}
        spheres_self = dict(zip(zip(own.link.tolist(), own.other.tolist()), own.distance))
        for key in set(exact_self) | set(spheres_self):
            d_h, d_s = exact_self.get(key, 0.1), spheres_self.get(key, 0.1)
            slack = deviation[key[0]] + deviation[key[1]] + 0.03 * abs(d_h) + 1e-6
            floor = d_h - 1e-6 if d_h > 1e-9 else -np.inf
            assert floor <= d_s <= max(d_h, 0.0) + slack, (key, d_h, d_s)
            self_compared += key in exact_self and key in spheres_self
    assert compared > 20 and self_compared > 20


def test_fitted_spheres_follow_a_box_within_the_tolerance():
    """Show the fitted spheres of a box lie inside it and reach within the tolerance of it.

    No sphere reaches out of the box; every surface point of a dense sample lies within the
    reported deviation of a sphere, and that deviation is about the tolerance.
    """
    box = trimesh.creation.box(extents=(0.1, 0.06, 0.3))
    tolerance = 0.01
    centres, radii, deviation = geometry_module.fitted_spheres(box.vertices, box.faces,
                                                               tolerance)
    half = np.array([0.05, 0.03, 0.15])
    # A sphere's farthest reach out of the box along each face normal.
    reach = np.abs(centres) + radii[:, None] - half
    assert reach.max() <= 1e-9
    # Denser than the fitting's own check: between its samples the surface may lie a little
    # farther out (the exact check does not rely on the deviation).
    surface, _ = trimesh.sample.sample_surface(box, 50000, seed=7)
    outside = np.concatenate([
        (np.linalg.norm(chunk[:, None] - centres[None], axis=2) - radii).min(axis=1)
        for chunk in np.array_split(surface, 10)])
    assert outside.max() <= deviation + 2e-3
    assert deviation <= 1.5 * tolerance
    assert 3 <= len(radii) <= 100


def test_rebuilt_geometry_takes_given_pairs_and_poses_its_own_shapes(
        panda_model, panda_geometry):
    """Show checked_pairs replaces the sampling, and geometries sharing shapes pose apart.

    The node rebuilds the geometry when a held joint moves, with the pairs sampled before;
    the link meshes are shared, the FCL objects posed per geometry.
    """
    some = panda_geometry.self_pairs[:3]
    assert len(panda_geometry.self_pairs) > len(some) > 0
    built = geometry_module._element_geometry.cache_info()
    other = RobotGeometry(panda_model, checked_pairs=some)
    assert other.self_pairs == tuple(some)
    after = geometry_module._element_geometry.cache_info()
    assert after.misses == built.misses, 'the meshes and hulls were built again'
    assert after.hits == built.hits + len(other.elements)
    box = Obstacle('box', 'box', pose_matrix([0.5, 0.0, 0.4]), size=(0.1, 0.1, 0.1))
    ready, folded = np.array(PANDA_READY), np.array(PANDA_READY) + [0.8, 0, 0, 0, 0, 0, 0]
    expected = [CollisionWorld(panda_geometry, [box]).clearance(q) for q in (ready, folded)]
    world_a = CollisionWorld(panda_geometry, [box])
    world_b = CollisionWorld(other, [box])
    world_a.robot.pose(ready)
    world_b.robot.pose(folded)  # moves only the other geometry's objects
    assert world_a.clearance(ready) == pytest.approx(expected[0], abs=1e-9)
    assert world_b.clearance(folded) == pytest.approx(expected[1], abs=1e-9)
    assert abs(expected[0] - expected[1]) > 0.01


# --- obstacles and SRDF ---------------------------------------------------------------------

def test_obstacle_validation_names_the_obstacle(tmp_path):
    """Show bad shapes, poses and missing mesh files are rejected with the obstacle's name."""
    with pytest.raises(InputError, match='crate'):
        Obstacle('crate', 'box', size=(0.1, -0.2, 0.1))
    with pytest.raises(InputError, match='crate'):
        Obstacle('crate', 'box', size=(0.1, float('nan'), 0.1))
    with pytest.raises(InputError, match='blob'):
        Obstacle('blob', 'cone', radius=0.1)
    with pytest.raises(InputError, match='ball'):
        Obstacle('ball', 'sphere', radius=0.0)
    with pytest.raises(ResourceError, match='part'):
        Obstacle('part', 'mesh', mesh_path=str(tmp_path / 'missing.stl'))
    with pytest.raises(InputError):
        pose_matrix((0, 0, 0), (0, 0, 0, 0))
    with pytest.raises(InputError):
        pose_matrix((0, float('inf'), 0))


def test_duplicate_obstacle_names_rejected(two_link_geometry):
    """Show two obstacles with one name are rejected, naming it."""
    ball = Obstacle('ball', 'sphere', pose_matrix((1, 1, 0)), radius=0.1)
    with pytest.raises(InputError, match='ball'):
        CollisionWorld(two_link_geometry, [ball, ball])


def test_srdf_disabled_pairs_parse_and_apply(panda_model, panda_geometry):
    """Show SRDF disable_collisions pairs parse and remove those links from the checked pairs."""
    srdf = """<?xml version="1.0"?>
<robot name="panda">
  <disable_collisions link1="panda_link0" link2="panda_link5" reason="Never"/>
  <disable_collisions link1="panda_link1" link2="panda_hand" reason="Never"/>
  <disable_collisions link1="panda_link2"/>
</robot>"""
    pairs = parse_srdf_disabled_pairs(srdf)
    assert pairs == frozenset({('panda_link0', 'panda_link5'), ('panda_link1', 'panda_hand')})
    names = panda_model.link_names

    def checked(geometry):
        return {frozenset((names[a], names[b])) for a, b in geometry.self_pairs}

    before = checked(panda_geometry)
    assert frozenset(('panda_link0', 'panda_link5')) in before
    after = checked(RobotGeometry(panda_model, pairs))
    assert after == before - {frozenset(p) for p in pairs}
    with pytest.raises(InputError, match='SRDF'):
        parse_srdf_disabled_pairs('<robot><disable_collisions link1="a"</robot>')


def _panda_scene_world(panda_geometry):
    """The Panda among a table, a post and a shelf (config/panda_scene.yaml's layout)."""
    return CollisionWorld(panda_geometry, [
        _box('table', (0.5, 0.0, -0.08), (1.2, 1.2, 0.04)),
        _box('post', (0.6, 0.0, 0.2), (0.1, 0.1, 0.5)),
        _box('shelf', (0.45, 0.0, 0.75), (0.3, 0.3, 0.02))])


def _fcl_collides(world, q, exact=True):
    """The verdict of FCL on every element-obstacle pair and every checked pair at q.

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
            geometry_module.MESH_SEARCH_MARGIN

    return any(collide(e, lambda _, o=o: world._objects[o], robot.is_mesh[e])
               for e in range(len(robot.element_links)) for o in world.active_obstacles) or \
        any(collide(i, lambda x, j=j: robot.shape(j, x), robot.is_mesh[i] or robot.is_mesh[j])
            for i, j in zip(*robot.self_element_pairs))


def test_collision_check_agrees_with_fcl_on_every_pair(panda_model, panda_geometry):
    """Show both checks give FCL's verdict on all pairs, one q or a motion.

    The exact check screens its pairs with rigorous bounds (cover spheres), the search's
    (hulls) on the fitted spheres; FCL decides what they leave. The reference here asks FCL
    about every pair.
    """
    world = _panda_scene_world(panda_geometry)
    rng = np.random.default_rng(3)
    Q = rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (150, 7))
    for exact in (True, False):
        reference = np.array([_fcl_collides(world, q, exact) for q in Q])
        assert 0 < reference.sum() < len(Q)  # both verdicts occur
        single = np.array([world.in_collision(q, exact=exact) for q in Q])
        np.testing.assert_array_equal(single, reference)
        first = int(np.argmax(reference))
        assert world.first_collision(Q, exact=exact) == first


def test_spheres_leave_fcl_few_pairs_along_motions(panda_model, panda_geometry, monkeypatch):
    """Show the search's check along dense motions keeps FCL's verdicts with few FCL calls.

    The wrist links' bounding spheres overlap in every configuration; the fitted spheres
    clear most such pairs, so FCL sees far fewer pairs than the bounding spheres leave.
    """
    world = CollisionWorld(panda_geometry, [])
    rng = np.random.default_rng(5)
    low, high = panda_model.lower_limits, panda_model.upper_limits
    samples = rng.uniform(low, high, (400, 7))
    touching = [q for q in samples if _fcl_collides(world, q, exact=False)]
    free = [q for q in samples if not _fcl_collides(world, q, exact=False)]
    firsts, calls, open_checks = [], 0, 0
    original = fcl.collide

    def counted(*args):
        nonlocal calls
        calls += 1
        return original(*args)

    for q_a, q_b in zip(free[:12], touching[:6] + free[12:18]):
        Q = q_a + np.linspace(0.0, 1.0, 80)[:, None] * (q_b - q_a)
        single = [_fcl_collides(world, q, exact=False) for q in Q]
        first = single.index(True) if any(single) else -1
        checked = Q if first < 0 else Q[:first + 1]
        open_checks += int(np.sum(panda_geometry.element_pair_gaps(
            panda_model.link_pose_batch(checked)) < 1e-9))
        monkeypatch.setattr(fcl, 'collide', counted)
        assert world.first_collision(Q, exact=False) == first
        monkeypatch.setattr(fcl, 'collide', original)
        firsts.append(first)
    assert any(f < 0 for f in firsts) and any(f > 0 for f in firsts)
    assert calls < 0.2 * open_checks, (calls, open_checks)


def test_base_on_a_table_is_bounded_once_and_repels_nothing(panda_model, panda_geometry):
    """Show the base (no joint moves it) keeps its contact verdict but adds no proximity.

    Its bounds are measured once per world; the demo's table, 6 cm under it, is within an
    influence distance of 0.1 m, yet no proximity names the base (its force would map to no
    torque), while a table cutting into it makes every configuration collide.
    """
    base = panda_model.link_index('panda_link0')
    below = CollisionWorld(panda_geometry, [_box('table', (0.5, 0.0, -0.08), (1.2, 1.2, 0.04))])
    assert list(below.fixed_elements) == list(np.nonzero(
        panda_geometry.element_links == base)[0])
    rng = np.random.default_rng(6)
    for q in rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (10, 7)):
        proximities = below.obstacle_proximities(q, np.array([0.1]))
        assert all(p.link != base for p in proximities)
        gaps = below.batch_gaps(panda_model.link_pose_batch(q[None]), 0.1)[0]
        assert 0.0 < gaps[below.fixed_elements].min() < 0.06
    cutting = CollisionWorld(panda_geometry, [_box('table', (0.5, 0.0, 0.0), (1.2, 1.2, 0.04))])
    assert all(cutting.in_collision(q) for q in
               rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (5, 7)))


def test_padding_counts_near_configurations_as_collisions(two_link_model, two_link_geometry):
    """Show a configuration 3 mm from a box collides with 5 mm padding and not with 1 mm."""
    # The arm stretched along x reaches x = 2.02 (l1 = l2 = 1, 2 cm end caps); the box face
    # is at x = 2.023.
    world = CollisionWorld(two_link_geometry, [_box('wall', (2.123, 0.0, 0.0), (0.2, 1, 1))])
    q = np.zeros(2)
    clearance = world.clearance(q)
    assert 0.0 < clearance < 0.005
    # Padding is the search's (hull) check's; the exact check refuses one.
    assert world.first_collision([q], exact=False, padding=0.005) == 0
    assert world.first_collision([q], exact=False, padding=0.5 * clearance) == -1
    assert world.first_collision([q], exact=False) == -1
    assert world.first_collision([q]) == -1
    with pytest.raises(ValueError, match='padding'):
        world.first_collision([q], padding=0.005)


def test_clearance_over_many_configurations_is_the_smallest_single_one(panda_model,
                                                                       panda_geometry):
    """Show the batched clearance of a path is the minimum of its configurations' ones."""
    world = _panda_scene_world(panda_geometry)
    rng = np.random.default_rng(4)
    Q = [q for q in rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (80, 7))
         if not world.in_collision(q)][:40]
    singles = [world.clearance(q) for q in Q]
    assert world.clearance(np.array(Q)) == pytest.approx(min(singles), abs=1e-12)
    assert world.clearance(np.array(Q), chunk=7) == pytest.approx(min(singles), abs=1e-12)
    assert world.clearance(np.array(Q), cutoff=0.5 * min(singles)) == 0.5 * min(singles)


def test_reach_radius_holds_the_robot_and_culls_only_unreachable_obstacles(panda_model,
                                                                           panda_geometry):
    """Show every link sphere lies within reach_radius, and only farther obstacles are culled."""
    reach = panda_geometry.reach_radius()
    rng = np.random.default_rng(6)
    for q in rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (50, 7)):
        T = panda_geometry.pose(q)
        centres = panda_geometry.element_sphere_centres(T)
        assert np.all(np.linalg.norm(centres, axis=1) + panda_geometry.element_radii <= reach)
    near = _box('near', (reach + 0.5, 0.0, 0.0), (0.1, 0.1, 0.1))
    far = _box('far', (reach + 1.5, 0.0, 0.0), (0.1, 0.1, 0.1))
    world = CollisionWorld(panda_geometry, [far, near])
    np.testing.assert_array_equal(world.active_obstacles, [1])
    # Queries about the active obstacle still name it by its index in the world.
    reaching = np.array(PANDA_READY)
    assert world.clearance(reaching) == pytest.approx(
        CollisionWorld(panda_geometry, [near]).clearance(reaching))
    assert [p.other for p in world.obstacle_proximities(reaching, np.full(2, 10.0))] \
        and all(p.other == 1 for p in world.obstacle_proximities(reaching, np.full(2, 10.0)))


def test_queries_and_rebuilt_worlds_build_no_new_fcl_objects(two_link_geometry, monkeypatch):
    """Show point probes and worlds rebuilt from the same obstacles make no CollisionObject.

    python-fcl keeps 32 bytes of every CollisionObject it builds; a node that built one per
    probe and per obstacle and goal grew without bound (23.6 KB per two-link plan).
    """
    obstacles = [_box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2)),
                 Obstacle('ball', 'sphere', pose_matrix((1.5, 0.0, 0.0)), radius=0.1)]
    first = CollisionWorld(two_link_geometry, obstacles)
    built = []
    real = fcl.CollisionObject

    def counting(*args):
        built.append(args)
        return real(*args)
    monkeypatch.setattr(fcl, 'CollisionObject', counting)
    again = CollisionWorld(two_link_geometry, [_box('b', (0.5, 0.5, 0.0), (0.2, 0.2, 0.2)),
                                               obstacles[1]])
    assert len(built) == 1  # the world's point probe; the obstacles' objects are reused
    probes = [again.point_proximities(np.array([0.5, y, 0.0]), np.full(2, 0.5))
              for y in (0.2, 0.25, 0.3)]
    assert len(built) == 1
    assert [len(found) for found in probes] == [1, 1, 1]
    assert [found[0][0] for found in probes] == pytest.approx([0.2, 0.15, 0.1], abs=1e-5)
    assert again.clearance(np.zeros(2)) == pytest.approx(first.clearance(np.zeros(2)))
    moved = CollisionWorld(two_link_geometry, [_box('b', (0.5, 0.6, 0.0), (0.2, 0.2, 0.2))])
    assert len(built) == 3 and moved.clearance(np.zeros(2)) > first.clearance(np.zeros(2))
