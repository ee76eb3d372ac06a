# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.escapes: the tree, and the tool's retreat and lift out of narrow goals."""

import numpy as np
import pytest

from conftest import config_path, PANDA_READY
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.budget import Budget
from workspace_pf_planner.planning.escapes.lift import lift
from workspace_pf_planner.planning.escapes.retreat import retreat
from workspace_pf_planner.planning.escapes.tree import retreat_from_roots, Tree
from workspace_pf_planner.planning.planner import Planner

from .support import cage_planner, check_reached_plan, two_link_planner_with


def _cubby_around_the_hand(panda_model, q):
    """Four walls and a floor around the Panda's hand at ``q``, open above (a shelf bay)."""
    T = panda_model.link_transforms(q)['panda_hand_tcp']
    centre = T[:3, 3]
    walls = [Obstacle(name, 'box', pose_matrix(centre + offset), size=size) for name, offset, size
             in (('floor', (0, 0, -0.04), (0.3, 0.3, 0.01)),
                 ('left', (0, 0.14, 0.03), (0.3, 0.01, 0.14)),
                 ('right', (0, -0.14, 0.03), (0.3, 0.01, 0.14)),
                 ('front', (0.1, 0, 0.03), (0.01, 0.3, 0.14)),
                 ('back', (-0.13, 0, 0.03), (0.01, 0.3, 0.14)))]
    return walls, T


def test_tool_retreats_out_of_a_cubby_along_its_axis(panda_model):
    """Show the retreat moves the tool straight back along its z axis, orientation kept.

    The Panda's hand points down into a bay open above; the retreat must leave it upward
    (the tool's -z), each step free, and end clear of the walls. With a retreat distance of
    0 there is no retreat.
    """
    q = np.array(PANDA_READY)
    walls, T = _cubby_around_the_hand(panda_model, q)
    params = PlannerParameters.from_yaml(config_path('panda.yaml'))
    planner = Planner(CollisionWorld(RobotGeometry(panda_model), walls), params)
    assert 0.0 < planner.world.clearance(q) < 0.1
    path = retreat(planner.motion, planner.tool_points, q, 0.3)
    assert len(path) == 31
    end = panda_model.link_transforms(path[-1])['panda_hand_tcp']
    np.testing.assert_allclose(end[:3, 3], T[:3, 3] - 0.3 * T[:3, 2], atol=0.006)
    np.testing.assert_allclose(end[:3, :3], T[:3, :3], atol=0.02)
    assert all(planner.motion.verified_motion_valid(a, b, 0.005) for a, b in zip(path, path[1:]))
    assert planner.world.clearance(path[-1]) > 0.05
    assert len(retreat(planner.motion, planner.tool_points, q, 0.0)) == 1


@pytest.mark.slow
def test_tool_lifts_out_of_a_cage_goal_where_retreats_are_blocked():
    """Show the lift takes the hand out of a cage goal (MotionBenchMaker), and the plan home.

    Backing the hand out along its axis is blocked within 2 cm: the wrist housing meets the
    cage's lower front bar. The lift raises the tool and draws it back toward the base with
    valid moves; the whole plan is then found and independently verified. (With step_size
    0.03 a descent from the lift's end reached the start alone; with 0.05 it stalls and the
    trees finish from the lift's end.)
    """
    planner, start, goal = cage_planner(time_limit=20.0)
    params, model = planner.params, planner.model
    backed = retreat(planner.motion, planner.tool_points, goal, params.goal_retreat_distance)
    assert len(backed) <= 3
    lifted = lift(planner.motion, planner.tool_points, goal)
    tcp = model.link_index('panda_hand_tcp')
    rise = (model.link_pose_array(lifted[-1])[tcp, 2, 3] -
            model.link_pose_array(goal)[tcp, 2, 3])
    assert rise > 0.2
    assert all(planner.motion.search_motion_valid(a, b, 0.02) for a, b in zip(lifted, lifted[1:]))
    check_reached_plan(planner, planner.plan(start, goal), start, goal)


def test_every_root_of_a_tree_retreats_and_the_blocked_ones_are_told():
    """Show each root of a goal tree grows its retreat, not only the first.

    The first root is the cage goal, whose retreat the front bar blocks within 3 cm; the
    second is the ready posture, whose retreat runs its full 30 cm below that root.
    """
    planner, _, goal = cage_planner()
    tree = Tree([goal.copy(), np.array(PANDA_READY)], [-1, -1])
    distance = planner.params.goal_retreat_distance
    blocked = retreat_from_roots(planner.motion, planner.tool_points, tree, distance)
    assert blocked == [0]

    def below(root):
        return [k for k in range(2, len(tree.nodes)) if tree.path_to(k)[0] is tree.nodes[root]]
    assert len(below(0)) <= 3
    assert len(below(1)) == round(distance / 0.01)
    assert len(below(0)) + len(below(1)) == len(tree.nodes) - 2


def test_planar_arm_has_no_retreat_out_of_its_plane():
    """Show the two-link arm, whose tool z axis leaves its plane, gets no retreat nodes."""
    planner = two_link_planner_with([])
    assert len(retreat(planner.motion, planner.tool_points, np.array([0.3, 0.4]), 0.3)) == 1


def test_tree_paths_run_from_the_root_and_extensions_stop_at_the_target():
    """Show a Tree's chains and paths, and an extension that stops at its target."""
    planner = two_link_planner_with([])
    tree = Tree.chain([np.zeros(2), np.array([0.1, 0.0])])
    end = tree.grow_chain(0, [np.array([0.0, 0.1]), np.array([0.0, 0.2])])
    assert end == 3 and tree.parents == [-1, 0, 0, 2]
    np.testing.assert_array_equal(tree.path_to(3), [[0.0, 0.0], [0.0, 0.1], [0.0, 0.2]])
    assert tree.nearest(np.array([0.09, 0.01])) == 1
    new = tree.extend(planner.motion, np.array([0.4, 0.0]), 0.1, 0.03)
    np.testing.assert_allclose(tree.nodes[new], [0.2, 0.0])
    assert tree.parents[new] == 1
    budget = Budget(planner.params)
    reached = tree.connect(planner.motion, np.array([0.5, 0.0]), 0.1, 0.03, budget)
    np.testing.assert_allclose(tree.nodes[reached], [0.5, 0.0])
    assert tree.extend(planner.motion, np.array([0.5, 0.0]), 0.1, 0.03) is None
