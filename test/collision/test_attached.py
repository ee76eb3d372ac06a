# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of held objects: a can, or a box, carried out of a MotionBenchMaker shelf by the hand."""

import dataclasses
import os

import fcl
import numpy as np
import pytest
import yaml

from conftest import config_path, PANDA_SHARE, PANDA_URDF, REPO_ROOT, write_yaml
from workspace_pf_planner.collision.attached import attach, AttachedObject
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.scene import load_scene, resolve_problem

SCENE = os.path.join(REPO_ROOT, 'test', 'data', 'shelf_pick_scene.yaml')
FINGERS = ('panda_leftfinger', 'panda_rightfinger')


def _pick(scene_path):
    """Return a pick problem, and its geometries with and without the held object."""
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    problem = resolve_problem(load_scene(scene_path), RobotModel.from_urdf_file(
        PANDA_URDF, [PANDA_SHARE]), params.planned_joints or None)
    plain = problem.model.with_joints(problem.model.joint_names,
                                      problem.model.held_positions)
    bare = RobotGeometry(plain)
    held = RobotGeometry(problem.model, checked_pairs=bare.self_pairs)
    return params, problem, bare, held


@pytest.fixture(scope='module')
def pick():
    """Return the pick problem (held can), its geometries with and without the can."""
    return _pick(SCENE)


@pytest.fixture(scope='module')
def box_pick(tmp_path_factory):
    """Return the same pick holding a 5 x 5 x 11 cm box where the can was."""
    with open(SCENE, 'r', encoding='utf-8') as stream:
        document = yaml.safe_load(stream)
    (can,) = document['attached']
    document['attached'] = [{'name': 'Box3', 'link': can['link'], 'type': 'box',
                             'size': [0.05, 0.05, can['length']],
                             'position': can['position'], 'orientation': can['orientation']}]
    return _pick(write_yaml(tmp_path_factory.mktemp('box_pick'), document))


def carried_hits(model, path, held: AttachedObject, obstacles, step=0.005):
    """Return whether the held shape, moved with its link along ``path``, touches an obstacle.

    Independent of the planner's checks: FCL on the exact shapes at a dense interpolation.
    """
    link = model.link_index(held.link)
    geometry = fcl.Box(*held.shape.size) if held.shape.kind == 'box' else \
        fcl.Cylinder(held.shape.radius, held.shape.length)
    others = [fcl.CollisionObject(fcl.Box(*o.size) if o.kind == 'box' else
                                  fcl.Cylinder(o.radius, o.length),
                                  fcl.Transform(o.T_world_obstacle[:3, :3],
                                                o.T_world_obstacle[:3, 3]))
              for o in obstacles]
    for a, b in zip(path[:-1], path[1:]):
        count = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        for k in range(count + 1):
            T = model.link_pose_array(a + (b - a) * k / count)[link] @ held.shape.T_world_obstacle
            carried = fcl.CollisionObject(geometry, fcl.Transform(T[:3, :3], T[:3, 3]))
            if any(fcl.collide(carried, other, fcl.CollisionRequest(), fcl.CollisionResult())
                   for other in others):
                return True
    return False


def test_scene_attaches_the_can_to_the_hand_touching_the_fingers(pick):
    """The scene's attached entry is one more element of panda_hand; fingers are touch links."""
    _, problem, bare, held = pick
    (item,) = problem.model.attached_objects
    assert item.link == 'panda_hand' and set(FINGERS) <= set(item.touch_links)
    assert len(held.elements) == len(bare.elements) + 1
    can = len(held.elements) - 1
    assert problem.model.link_names[held.element_links[can]] == 'panda_hand'
    i, j = held.self_element_pairs
    partners = {problem.model.link_names[held.element_links[k]]
                for k in np.concatenate([i[j == can], j[i == can]])}
    assert 'panda_link5' in partners and 'panda_link0' in partners
    assert not partners & ({'panda_hand'} | set(FINGERS))


def test_held_can_collides_with_the_world_and_the_arm(pick):
    """A block on the held can's top touches the held robot, not the bare one."""
    _, problem, bare, held = pick
    q = problem.start
    T_can = problem.model.link_pose_array(q)[problem.model.link_index('panda_hand')] @ \
        problem.model.attached_objects[0].shape.T_world_obstacle
    block = Obstacle('block', 'box', pose_matrix(T_can[:3, 3] + T_can[:3, 2] * 0.06),
                     size=(0.02, 0.02, 0.02))
    assert CollisionWorld(held, [block]).in_collision(q)
    assert not CollisionWorld(bare, [block]).in_collision(q)
    assert not CollisionWorld(held, problem.obstacles).in_collision(q)


def test_pick_and_place_carries_the_can_out_of_the_shelf(pick):
    """With the can held the plan carries it out free; without, the same can would hit."""
    _carries_out_and_matters(*pick)


def test_pick_and_place_carries_a_box_out_of_the_shelf(box_pick):
    """With a box held the plan carries it out free; without, the same box would hit."""
    _, problem, _, _ = box_pick
    assert problem.model.attached_objects[0].shape.kind == 'box'
    _carries_out_and_matters(*box_pick)


def _carries_out_and_matters(params, problem, bare, held):
    """Plan with the held object and without it; assert the first free, the second not."""
    item = problem.model.attached_objects[0]
    planner = Planner(CollisionWorld(held, problem.obstacles), params)
    result = planner.plan(problem.start, problem.goal)
    assert result.status == 'reached', result.message
    path = result.trajectory.positions
    truth = CollisionWorld(bare, problem.obstacles)
    assert not carried_hits(problem.model, path, item, problem.obstacles)
    for a, b in zip(path[:-1], path[1:]):
        motion = a + (b - a) * np.linspace(0.0, 1.0, 20)[:, None]
        assert truth.first_collision(motion) < 0
    blind = Planner(truth, params).plan(problem.start, problem.goal)
    assert blind.status == 'reached', blind.message
    assert carried_hits(problem.model, blind.trajectory.positions, item, problem.obstacles)


def test_attach_refuses_unknown_links_and_repeated_names(pick):
    """An object on a link the robot lacks, or two objects of one name, are refused."""
    _, problem, _, _ = pick
    item = problem.model.attached_objects[0]
    with pytest.raises(InputError, match='no link'):
        attach(problem.model, [dataclasses.replace(item, link='gripper')])
    with pytest.raises(InputError, match='unique'):
        attach(problem.model, [item, item])


def test_scene_attached_entries_are_checked(tmp_path):
    """An attached entry without a link, or with touch_links not a list, is refused."""
    for entry, words in (({'name': 'a', 'type': 'sphere', 'radius': 0.1,
                           'position': [0, 0, 0]}, 'needs the link'),
                         ({'name': 'a', 'link': 'panda_hand', 'type': 'sphere', 'radius': 0.1,
                           'position': [0, 0, 0], 'touch_links': 'x'}, 'touch_links')):
        path = write_yaml(tmp_path, {'start': {}, 'goal': {}, 'attached': [entry]})
        with pytest.raises(InputError, match=words):
            load_scene(path)
