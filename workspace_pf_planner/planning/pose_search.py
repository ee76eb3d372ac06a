# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Planning to a pose of the tool: the pose field's descent, goal configurations, escapes.

No inverse kinematics: the tool's points descend to where the pose puts them
(``pose_goal``). Where that descent stalls, goal configurations are found by the same
forces: seeds descend on the tool's attraction alone, through the obstacles, and the ends
that are collision-free serve (``goal_configurations``). The plan then goes from the start
to them as a joint goal's does, the tree joining any of them.
"""

import math
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .. import kernels
from .budget import Budget
from .control_points import ControlPoints
from .escapes import escape
from .field import PotentialField
from .finish import finish_path
from .pose_goal import (pose_control_points, pose_targets, pose_test, PoseGoal, PoseTest,
                        reach_bound, rotation_angle)
from .result import PlanResult, Status
from .search import Search

# Goal configurations the escapes get at most, and how far apart they are [rad].
GOAL_CONFIGURATIONS = 4
GOAL_APART = 0.3
# Seeds of the goal-configuration search: per batch, in all, and their spread about the
# start and the stalled descent's end [rad].
SEED_BATCH = 32
GOAL_SEEDS = 512
LOCAL_SPREAD = 0.5
# Each seed's descent: its steps, the most λ of its metric step (it is the tool points'
# squared error where that is less: the step becomes Gauss-Newton's at the pose and
# converges there in a few steps), and its longest step [rad]. It is no path, so its steps
# may be longer than the descent's.
SEED_ITERATIONS = 60
SEED_DAMPING = 1e-3
SEED_STEP = 0.3
# The share of the time limit the goal search may take.
GOAL_SEARCH_SHARE = 0.4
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
        goals, tried = goal_configurations(search, field_, test,
                                           (np.asarray(path[-1]), start))
        stats['goal_configurations'] = len(goals)
        if not goals and not budget.preempted():
            return _result(planner, goal, link, Status.GOAL_UNREACHABLE,
                           f'no collision-free configuration found that reaches the pose '
                           f'(descents on the tool\'s attraction from {tried} seeds)',
                           np.array(path), budget, stats)
        if goals:
            search.goal, search.other_goals = goals[0], goals[1:]
            search.field = PotentialField(world, params, search.goal)
            path, reason = to_configuration(search, start)
    if reason == Status.REACHED:
        path, reason = finish_path(search, np.array(path))
    path = np.array(path)
    if reason != Status.REACHED:
        return _result(planner, goal, link, reason, _failure_words(reason, params), path,
                       budget, stats)
    trajectory = planner.time_path(path)
    # The plan ends here, as a joint goal's does: the node measures the clearance after it
    # publishes the trajectory.
    planning_time = budget.elapsed()
    clearance = planner.trajectory_clearance(trajectory, path[0]) if measure_clearance \
        else float('nan')
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    return _result(planner, goal, link, Status.REACHED,
                   f'pose reached in {budget.iterations} iterations ({stats["descents"]} '
                   f'descents, {stats["random_walks"]} random walks, {stats["tree_nodes"]} '
                   f'tree nodes); path of {len(path)} waypoints, {length:.3f} rad, '
                   f'{trajectory.duration:.2f} s', path, budget, stats, trajectory,
                   clearance, length, planning_time)


def to_configuration(search: Search, start: np.ndarray) -> Tuple[List[np.ndarray], Status]:
    """Plan from ``start`` to ``search.goal`` as a joint goal is planned; return (path, reason).

    The straight motion where it is free, else the descent on ``search.field``, then the
    escapes, whose tree has ``search.other_goals`` as goal roots too. The stalled pose
    descent's path is not kept: it ends pressed against what held it, where neither
    shortcuts nor the tree's edges get through.
    """
    goal = search.goal
    if search.params.try_direct_motion and search.motion.shortcut_motion_valid(start, goal):
        return [start.copy(), goal.copy()], Status.REACHED
    path, reason = search.descend(search.field, start, goal)
    if reason != Status.REACHED and not search.budget.spent():
        path, reason = escape(search, path)
    return path, reason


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
                        near: Sequence[np.ndarray]) -> Tuple[List[np.ndarray], int]:
    """Return collision-free configurations at the pose, found by the tool's attraction.

    Seeds descend on the tool points' attraction alone, through the obstacles
    (``kernels.pose_seed_descents``: the field's damped metric step without repulsion or
    contact checks, IK by the tool's forces; only the end serves). The seeds come in
    batches of SEED_BATCH: a quarter about each configuration of ``near`` (the start, where
    the descent stalled: LOCAL_SPREAD rad about it, so that the arm keeps that posture),
    the rest uniform in the sampling bounds. The ends that reach the pose are checked on
    the exact meshes, nearest ``near[-1]`` first. Stops after the first batch that gives one
    (up to GOAL_CONFIGURATIONS, GOAL_APART rad apart), after GOAL_SEEDS seeds, or at
    GOAL_SEARCH_SHARE of the time limit. Returns the configurations and the seeds tried.
    """
    world, model, params = search.world, search.model, search.params
    budget = search.budget
    low, high = model.sampling_bounds()
    deadline = min(budget.deadline, time.perf_counter() + GOAL_SEARCH_SHARE * params.time_limit)
    points = field_.attractive_points
    found: List[np.ndarray] = []
    tried = 0
    while tried < GOAL_SEEDS and time.perf_counter() < deadline and not budget.preempted():
        seeds = search.rng.uniform(low, high, (SEED_BATCH, model.dof))
        quarter = SEED_BATCH // 4
        for k, q in enumerate(near[-2:]):
            seeds[k * quarter:(k + 1) * quarter] = np.clip(
                q + LOCAL_SPREAD * search.rng.standard_normal((quarter, model.dof)), low,
                high)
        tried += SEED_BATCH
        ends = seed_descents(model, points, field_.goal_positions, test,
                             float(params.switch_distance), seeds)
        for q in ends[np.argsort(np.linalg.norm(ends - near[-1], axis=1))]:
            if len(found) >= GOAL_CONFIGURATIONS or time.perf_counter() >= deadline:
                break
            if any(np.linalg.norm(q - other) < GOAL_APART for other in found):
                continue
            if not world.in_collision(q, exact=True):
                found.append(q.copy())
        if found:
            break
    search.stats['goal_seeds'] = tried
    return found, tried


def seed_descents(model, points: ControlPoints, targets: np.ndarray, test: PoseTest,
                  switch_distance: float, seeds: np.ndarray) -> np.ndarray:
    """Return the ends of the seeds' descents (``kernels.pose_seed_descents``) at the pose.

    Args:
        model: the robot model.
        points: the tool's attractive points (``pose_control_points``), on one link.
        targets: where the pose puts them (P, 3) [m].
        test: the pose test (its tolerances, already the descent's aim).
        switch_distance: where the attraction turns from quadratic to conic [m].
        seeds: (S, n) configurations.

    Returns:
        (R, n) the ends that reached the pose, in the seeds' order.
    """
    Q = np.array(seeds, dtype=float, order='C')
    reached = kernels.pose_seed_descents(
        Q, model.kernel_kinematics, model.kernel_jacobians, int(points.links[0]),
        np.ascontiguousarray(points.points, dtype=float),
        np.ascontiguousarray(targets, dtype=float), float(points.gains[0]),
        float(switch_distance), SEED_DAMPING, SEED_STEP, SEED_ITERATIONS,
        np.ascontiguousarray(test.pose_rotation, dtype=float),
        np.ascontiguousarray(test.pose_position, dtype=float), float(test.position_tolerance),
        float(test.orientation_tolerance), np.ascontiguousarray(model.lower_limits, float),
        np.ascontiguousarray(model.upper_limits, float))
    return Q[reached]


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
            clearance: Optional[float] = None, length: float = 0.0,
            planning_time: Optional[float] = None) -> PlanResult:
    """Return the PlanResult with the pose errors at the path's end.

    ``planning_time`` None: the budget's time so far.
    """
    if planning_time is None:
        planning_time = budget.elapsed()
    T = planner.model.link_pose_array(path[-1])[planner.model.link_index(link)]
    position_error, angle = goal.errors(T)
    if status != Status.REACHED:
        message = f'{message}; the tool ends {position_error * 1e3:.1f} mm and ' \
            f'{math.degrees(angle):.2f} deg from the pose'
    if clearance is None:
        clearance = planner.motion.path_clearance(path[::10])
    return PlanResult(status, message, planner.model.joint_names, path, budget.iterations,
                      planning_time, clearance, trajectory, length, stats, position_error,
                      angle)
