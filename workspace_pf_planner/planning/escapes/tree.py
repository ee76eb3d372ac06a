# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A bidirectional tree (RRT-Connect) whose trees also grow by short descents."""

import math
from typing import List, Optional, Sequence

import numpy as np

from ..budget import Budget
from ..control_points import ControlPoints
from ..field import PotentialField
from ..motion_check import MotionChecker
from ..result import Status
from ..search import Search
from .lift import lift
from .retreat import retreat
from .tool_line import TOOL_STEP

# The straight-extension length as a fraction of the joint ranges' RMS.
TREE_STEP = 0.1
# A descent extension every so many rounds, and its iterations.
DESCENT_EVERY = 10
TREE_DESCENT_ITERATIONS = 60
# The round that lifts out of blocked roots, and the iterations of the descent from the lift's
# end: lifting in the first rounds slows problems whose roots' retreats are merely short.
LIFT_ROUND = 30
LIFT_DESCENT_ITERATIONS = 300


class Tree:
    """A search tree in joint space: configurations and each one's parent (-1 at the root)."""

    def __init__(self, nodes: List[np.ndarray], parents: List[int]):
        """Keep the nodes and their parents' indices."""
        self.nodes = nodes
        self.parents = parents

    @classmethod
    def chain(cls, configurations: Sequence[np.ndarray]) -> 'Tree':
        """Return a tree that is one chain, rooted at the first configuration."""
        return cls(list(configurations), [-1] + list(range(len(configurations) - 1)))

    def grow_chain(self, parent: int, configurations) -> int:
        """Append ``configurations`` as a chain below node ``parent``; return its last node.

        That is ``parent`` when there are none.
        """
        for q in configurations:
            self.nodes.append(np.asarray(q))
            self.parents.append(parent)
            parent = len(self.nodes) - 1
        return parent

    def nearest(self, target: np.ndarray) -> int:
        """Return the index of the node nearest ``target`` in joint space."""
        return _nearest(np.array(self.nodes), target)

    def path_to(self, index: int) -> List[np.ndarray]:
        """Return the configurations from the root to node ``index``."""
        path = []
        while index >= 0:
            path.append(self.nodes[index])
            index = self.parents[index]
        return path[::-1]

    def extend(self, motion: MotionChecker, target: np.ndarray, max_step: float,
               resolution: float) -> Optional[int]:
        """Add a node up to ``max_step`` from the nearest toward ``target``; its index or None.

        None when the target is a node already or the search's check blocks the move.
        """
        nodes = np.array(self.nodes)
        nearest = _nearest(nodes, target)
        q_near = nodes[nearest]
        delta = target - q_near
        distance = float(np.linalg.norm(delta))
        if distance < 1e-9:
            return None
        q_new = q_near + delta * min(1.0, max_step / distance)
        if not motion.search_motion_valid(q_near, q_new, resolution):
            return None
        self.nodes.append(q_new)
        self.parents.append(nearest)
        return len(self.nodes) - 1

    def connect(self, motion: MotionChecker, target: np.ndarray, max_step: float,
                resolution: float, budget: Budget) -> Optional[int]:
        """Extend toward ``target`` until it is a node (its index) or blocked (None).

        Gives up (None) when the budget ends: a long connect may take many extensions.
        """
        while not budget.spent():
            nodes = np.array(self.nodes)
            nearest = _nearest(nodes, target)
            if float(np.linalg.norm(nodes[nearest] - target)) < 1e-9:
                return nearest
            new = self.extend(motion, target, max_step, resolution)
            if new is None:
                return None
            if float(np.linalg.norm(self.nodes[new] - target)) < 1e-9:
                return new
        return None


def retreat_from_roots(motion: MotionChecker, tool: Optional[ControlPoints], tree: Tree,
                       distance: float) -> List[int]:
    """Grow a chain below every root of ``tree`` by the tool's retreat (``retreat``).

    Returns the roots whose retreat falls short of ``distance``.
    """
    blocked = []
    for root in [k for k, parent in enumerate(tree.parents) if parent < 0]:
        moved = retreat(motion, tool, tree.nodes[root], distance)
        tree.grow_chain(root, moved[1:])
        if len(moved) - 1 < round(distance / TOOL_STEP):
            blocked.append(root)
    return blocked


def _nearest(nodes: np.ndarray, target: np.ndarray) -> int:
    return int(np.argmin(np.linalg.norm(nodes - target, axis=1)))


def _joined(trees: Sequence[Tree], side: int, node: int, other_node: int
            ) -> List[np.ndarray]:
    """Return the start-to-goal path through node of trees[side] and other_node of the other."""
    path = trees[side].path_to(node) + trees[1 - side].path_to(other_node)[::-1][1:]
    return path if side == 0 else path[::-1]


def bidirectional_tree(search: Search, start_path: Sequence[np.ndarray]
                       ) -> Optional[List[np.ndarray]]:
    """Return a start-to-goal path found by RRT-Connect with descents, or None.

    The start tree is seeded with the descent path so far. Each round samples a
    configuration, extends one tree toward it by a straight move, and connects the other
    tree to the new node. Every few rounds a tree's newest node descends instead: the
    trees take turns, each descending toward the other tree's node nearest to it (in the
    field whose goal is that node; reaching it joins the trees), and the other tree then
    tries to connect to where the descent ended. Edges are checked on the convex hulls
    at a coarse resolution; the caller verifies the final path exactly.
    """
    motion, budget, rng, stats = search.motion, search.budget, search.rng, search.stats
    model = search.model
    low, high = model.sampling_bounds()
    coarse = motion.search_resolution
    max_step = TREE_STEP * float(np.linalg.norm(high - low)) / math.sqrt(model.dof)
    # The start tree keeps the descent path.
    start_nodes = [np.asarray(q) for q in start_path[::max(1, len(start_path) // 50)]]
    if not np.array_equal(start_nodes[-1], start_path[-1]):
        start_nodes.append(np.asarray(start_path[-1]))
    # A pose goal's other goal configurations are roots of the goal tree too: reaching any
    # of them reaches the pose.
    goals = [search.goal.copy()] + [np.array(q) for q in search.other_goals]
    trees = [Tree.chain(start_nodes), Tree(goals, [-1] * len(goals))]
    # Both trees also grow from their roots the way a gripper leaves a shelf (retreat)
    # or, where that is blocked sooner and the trees have not met by round LIFT_ROUND,
    # a cage (lift): the trees' random extensions rarely get out of a narrow goal. Every
    # goal root does: where one configuration at a pose is held by a bar, another (a
    # different posture of the arm) may get out. From the lifts' ends, the farthest first,
    # descents head for the other tree's root.
    distance = search.params.goal_retreat_distance
    blocked = [(side, root) for side, tree in enumerate(trees)
               for root in retreat_from_roots(motion, search.tool, tree, distance)]
    round_ = 0
    descents = 0
    while not budget.spent():
        round_ += 1
        if round_ == LIFT_ROUND:
            lifted = []
            for side, root in blocked:
                if budget.spent():
                    break
                chain = lift(motion, search.tool, trees[side].nodes[root])[1:]
                if chain:
                    lifted.append((len(chain), side, trees[side].grow_chain(root, chain)))
            for _, side, end in sorted(lifted, key=lambda item: -item[0]):
                joined = _descend_between(search, trees, side, end, 0,
                                          LIFT_DESCENT_ITERATIONS, max_step)
                if joined is not None:
                    return joined
            continue
        if round_ % DESCENT_EVERY == 0:
            side = descents % 2
            descents += 1
            source = len(trees[side].nodes) - 1
            # Aim at the other tree where it is nearest (RRT-Connect's idea, by descent):
            # it joins narrow passages more often than aiming at the other tree's root.
            aim = trees[1 - side].nearest(trees[side].nodes[source])
            joined = _descend_between(search, trees, side, source, aim,
                                      TREE_DESCENT_ITERATIONS, max_step)
            if joined is not None:
                return joined
            continue
        a, b = (0, 1) if round_ % 2 else (1, 0)
        sample = rng.uniform(low, high)
        new = trees[a].extend(motion, sample, max_step, coarse)
        if new is None:
            continue
        stats['tree_nodes'] += 1
        connected = trees[b].connect(motion, trees[a].nodes[new], max_step, coarse, budget)
        if connected is not None:
            stats['tree_nodes'] += 1
            return _joined(trees, a, new, connected)
    return None


def _descend_between(search: Search, trees: Sequence[Tree], side: int, source: int,
                     aim: int, iterations: int, max_step: float
                     ) -> Optional[List[np.ndarray]]:
    """Descend from node ``source`` of ``trees[side]`` toward node ``aim`` of the other.

    The descent's configurations join the tree (every fifth, and its end). Returns the
    joined start-to-goal path when the descent reaches ``aim``, or when the other tree then
    connects to where it ended; None otherwise.
    """
    tree, other = trees[side], trees[1 - side]
    target = other.nodes[aim]
    aimed = search.field if side == 0 and aim == 0 else \
        PotentialField(search.world, search.params, target)
    descent, reason = search.descend(aimed, tree.nodes[source], target,
                                     max_iterations=iterations)
    steps = descent[1:]
    chain = steps[::5]
    if steps and (len(steps) - 1) % 5:
        chain.append(steps[-1])  # the end always: a reached descent ends on ``aim``
    parent = tree.grow_chain(source, chain)
    if reason == Status.REACHED:  # the descent ends on the other tree's node
        return _joined(trees, side, parent, aim)
    if parent != source:
        # The descent's end may see the other tree: try to connect to it.
        motion = search.motion
        connected = other.connect(motion, tree.nodes[parent], max_step,
                                  motion.search_resolution, search.budget)
        if connected is not None:
            return _joined(trees, side, parent, connected)
    return None
