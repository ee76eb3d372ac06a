# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Planning to a pose of the tool: the pose field's descent, goal configurations, escapes.

No inverse kinematics: the tool's points descend to where the pose puts them
(``pose_goal``). Where that descent stalls, the escapes need goal configurations for their
goal side; they are found by the same field, descents with only the tool's targets from
random collision-free seeds (IK by the forces, collision-aware), and the tree joins any of
them.
"""

import math
from typing import List, Optional, Tuple

import numpy as np

from .budget import Budget
from .escapes import escape
from .field import PotentialField
from .finish import finish_path
from .pose_goal import (pose_control_points, pose_targets, pose_test, PoseGoal, PoseTest,
                        reach_bound, rotation_angle)
from .result import PlanResult, Status
from .search import Search

# Goal configurations the escapes get (the first found), and the seeds tried for them.
GOAL_CONFIGURATIONS = 3
GOAL_SEEDS = 48
# Steps of each seed's descent, and the share of the time limit the goal search may take.
SEED_ITERATIONS = 400
GOAL_SEARCH_SHARE = 0.4
# Spread of the seeds about the stalled descent's end [rad].
LOCAL_SPREAD = 0.3
# Position error [m] within which a stalled pose descent tries again with smaller repulsion.
NEAR_POSE = 0.05


def plan_pose(planner, start: np.ndarray, goal: PoseGoal, should_stop=None,
              measure_clearance: bool = True) -> PlanResult:
    """Plan from ``start`` to ``goal`` with ``planner`` (see ``Planner.plan_pose``)."""
    params, model, world = planner.params, planner.model, planner.world
    names = model.joint_names
    budget = Budget(params, should_stop)
    start = np.asarray(start, float).reshape(-1)

    def early(status, message):
        return PlanResult(status, message, names, start[None].copy(),
                          planning_time=budget.elapsed())

    link = goal.link or planner.tool_link
    if link is None or link not in model.link_names:
        return early(Status.INVALID_INPUT, f'pose goal link {link!r} is not a link of the '
                     f'robot' if link else 'no tool link: the parameters give no attractive '
                     'point and the pose goal names no link')
    if not model.link_moved_by_planned_joints(link):
        return early(Status.INVALID_INPUT, f'no planned joint moves the pose goal link '
                     f'{link!r}')
    checked = planner._check_endpoints(start, None)
    if checked is not None:
        return early(*checked)
    centre, radius = reach_bound(model, link, start)
    distance = float(np.linalg.norm(np.asarray(goal.position) - centre))
    if distance > radius + goal.position_tolerance:
        return early(Status.GOAL_UNREACHABLE, f'the pose is outside the arm\'s reach: '
                     f'{link} at {list(goal.position)} is {distance:.3f} m from the first '
                     f'joint that moves it, which reaches at most {radius:.3f} m')
    points = pose_control_points(model, link, params.attractive_gain, goal.position_only)
    # No joint-space pull: the damped metric step moves nothing in the tool points' null
    # space, which keeps the arm's redundancy where the start has it.
    field_ = PotentialField(world, params, start, (points, pose_targets(points, goal)),
                            joint_gain=0.0)
    test = pose_test(model, goal, link)
    search = Search(planner.motion, planner.tool_points, field_, start.copy(), budget,
                    np.random.default_rng(params.random_seed))
    stats = search.stats
    path, reason = pose_descent(search, field_, start, test)
    if reason == Status.REACHED:
        search.goal = np.array(path[-1])
    elif reason in (Status.LOCAL_MINIMUM, Status.MAX_ITERATIONS) and \
            params.escape_local_minima and not budget.spent():
        goals, tried = goal_configurations(search, field_, test, np.asarray(path[-1]))
        stats['goal_configurations'] = len(goals)
        if not goals and not budget.preempted():
            return _result(planner, goal, link, Status.GOAL_UNREACHABLE,
                           f'no collision-free configuration found that reaches the pose '
                           f'(descents of the pose field from {tried} seeds)',
                           np.array(path), budget, stats)
        if goals:
            order = np.argsort([np.linalg.norm(q - path[-1]) for q in goals])
            search.goal = goals[order[0]]
            search.other_goals = [goals[k] for k in order[1:]]
            search.field = PotentialField(world, params, search.goal)
            path, reason = escape(search, path)
    if reason == Status.REACHED:
        path, reason = finish_path(search, np.array(path))
    path = np.array(path)
    if reason != Status.REACHED:
        return _result(planner, goal, link, reason, _failure_words(reason, params), path,
                       budget, stats)
    trajectory = planner.time_path(path)
    clearance = planner.trajectory_clearance(trajectory, path[0]) if measure_clearance \
        else float('nan')
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    return _result(planner, goal, link, Status.REACHED,
                   f'pose reached in {budget.iterations} iterations ({stats["descents"]} '
                   f'descents, {stats["random_walks"]} random walks, {stats["tree_nodes"]} '
                   f'tree nodes); path of {len(path)} waypoints, {length:.3f} rad, '
                   f'{trajectory.duration:.2f} s', path, budget, stats, trajectory,
                   clearance, length)


def pose_descent(search: Search, field_: PotentialField, q0: np.ndarray, test: PoseTest,
                 max_iterations: Optional[int] = None) -> Tuple[List[np.ndarray], Status]:
    """Descend on the pose field from ``q0``; return (path, reason).

    A descent that stalls within NEAR_POSE of the pose descends again from there in a field
    whose obstacles and link pairs near that configuration have a smaller ρ0 and η (what
    obstacles near a goal configuration get): a pose whose configurations pass near a link
    or an obstacle is otherwise held off by the repulsion.
    """
    path, reason = search.descend(field_, q0, q0, max_iterations, test)
    if reason != Status.LOCAL_MINIMUM or search.budget.spent():
        return path, reason
    model = search.model
    position, _ = _pose_errors(model, test, path[-1])
    if position > NEAR_POSE:
        return path, reason
    near = PotentialField(search.world, search.params, field_.q_goal,
                          (field_.attractive_points, field_.goal_positions), joint_gain=0.0,
                          scale_at=np.asarray(path[-1]))
    rest, reason = search.descend(near, path[-1], path[-1], max_iterations, test)
    return list(path) + list(rest[1:]), reason


def _pose_errors(model, test: PoseTest, q: np.ndarray) -> Tuple[float, float]:
    """Return the position error [m] and angle [rad] of ``test``'s link at ``q``."""
    T = model.link_pose_array(q)[test.pose_link]
    return float(np.linalg.norm(T[:3, 3] - test.pose_position)), \
        rotation_angle(test.pose_rotation, T[:3, :3])


def goal_configurations(search: Search, field_: PotentialField, test: PoseTest,
                        stalled: np.ndarray) -> Tuple[List[np.ndarray], int]:
    """Return collision-free configurations at the pose, found by the pose field's descents.

    Three seeds in four are drawn uniformly in the sampling bounds and descend for at most
    SEED_ITERATIONS steps on the tool's attraction alone, through the obstacles (no contact
    check, no repulsion: IK by the tool's forces; only the end serves). Every fourth is drawn
    near ``stalled`` (where the descent from the start stalled, LOCAL_SPREAD rad about it),
    hull-checked free, and descends on the whole pose field, contacts checked
    (``pose_descent``). Every end is checked on the exact meshes. Stops at
    GOAL_CONFIGURATIONS, after GOAL_SEEDS seeds, or at
    GOAL_SEARCH_SHARE of the time limit; the descents' steps are counted in
    ``stats['goal_search_iterations']``, not in the plan's iteration budget. Returns the
    configurations and the seeds tried.
    """
    world, model, params = search.world, search.model, search.params
    low, high = model.sampling_bounds()
    own = Budget(params, search.budget.should_stop)
    own.deadline = min(search.budget.deadline,
                       own.start + GOAL_SEARCH_SHARE * params.time_limit)
    own.max_iterations = 2 * GOAL_SEEDS * SEED_ITERATIONS  # the time share bounds it
    found: List[np.ndarray] = []
    tried = 0
    # The attraction alone, for the descents through the obstacles: inside one, the
    # repulsion (floored at MIN_DISTANCE) would hold the arm there.
    attraction = PotentialField(world, params.replace(repulsive_gain=0.0), field_.q_goal,
                                (field_.attractive_points, field_.goal_positions),
                                joint_gain=0.0)
    while tried < GOAL_SEEDS and len(found) < GOAL_CONFIGURATIONS and not own.spent():
        local = tried % 4 == 3
        seed = np.clip(stalled + LOCAL_SPREAD * search.rng.standard_normal(model.dof), low,
                       high) if local else search.rng.uniform(low, high)
        if local and world.in_collision(seed, exact=False):
            continue
        tried += 1
        search.budget, main = own, search.budget
        try:
            if local:
                descent, reason = pose_descent(search, field_, seed, test, SEED_ITERATIONS)
            else:
                descent, reason = search.descend(attraction, seed, seed, SEED_ITERATIONS,
                                                 test, contacts=False)
        finally:
            search.budget = main
        if reason == Status.REACHED and not world.in_collision(descent[-1], exact=True):
            found.append(np.array(descent[-1]))
    search.stats['goal_search_iterations'] = own.iterations
    return found, tried


def _failure_words(reason: Status, params) -> str:
    """Return what a failed pose plan's status means, with advice."""
    return {
        Status.LOCAL_MINIMUM: 'stuck in a local minimum of the potential short of the pose; '
                              'try a larger time_limit',
        Status.MAX_ITERATIONS: f'iteration limit of {params.max_iterations} reached',
        Status.TIMEOUT: f'time limit of {params.time_limit:g} s reached',
        Status.PREEMPTED: 'pre-empted by a newer request',
    }.get(reason, str(reason))


def _result(planner, goal: PoseGoal, link: str, status: Status, message: str,
            path: np.ndarray, budget: Budget, stats, trajectory=None,
            clearance: Optional[float] = None, length: float = 0.0) -> PlanResult:
    """Return the PlanResult with the pose errors at the path's end."""
    T = planner.model.link_pose_array(path[-1])[planner.model.link_index(link)]
    position_error, angle = goal.errors(T)
    if status != Status.REACHED:
        message = f'{message}; the tool ends {position_error * 1e3:.1f} mm and ' \
            f'{math.degrees(angle):.2f} deg from the pose'
    if clearance is None:
        clearance = planner.motion.path_clearance(path[::10])
    return PlanResult(status, message, planner.model.joint_names, path, budget.iterations,
                      budget.elapsed(), clearance, trajectory, length, stats,
                      position_error, angle)
