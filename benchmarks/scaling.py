# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""How the cost of a descent iteration and of a whole plan grows with obstacles and joints.

    python benchmarks/scaling.py [--obstacles 10 100 1000] [--repeats 7] [--configurations 200]
                                 [--plan-repeats 3] [--plan-time-limit 300]
                                 [--tables obstacles dof memory]

Three tables, medians of several runs:

* obstacles: the Panda among the demo scene's 3 obstacles plus 7 small boxes within reach
  (``robots.near_boxes``), and the rest of the count as boxes 3-8 m away (out of reach: what
  broad-phase culling should make free). Per-iteration time as benchmarks/iteration_cost.py
  measures it (along 10 descents between random collision-free configurations, the goal
  connection apart), and the full ``Planner.plan`` of config/panda_scene.yaml's start and goal
  with config/panda.yaml, its time limit raised to ``--plan-time-limit`` so that every count
  finishes, and with the YAML's own 2 s limit (status and time; that limit also time-boxes
  shortcutting to 0.3 s, so the short plans are cheaper than the long ones at 10). The
  plan's time inside FCL calls is shown beside it. The last row is the ratio of the largest
  count to the smallest.
* degrees of freedom: the two-link arm, the Panda and two Pandas in one URDF (14 joints):
  iteration time among each robot's scene obstacles, forward kinematics
  (``link_pose_array``, uncached), the 3 x n Jacobian of one point on the last link (forward
  kinematics cached) and of all attractive control points, and a free-space plan.
* memory: VmRSS of this process after loading the Panda, building its RobotGeometry, a
  CollisionWorld of 1,000 obstacles, and after one plan among them with config/panda.yaml's
  2 s limit (run first, in a fresh
  process, before the other tables allocate anything).
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np

BENCHMARKS = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(BENCHMARKS))
sys.path.insert(0, BENCHMARKS)

import robots  # noqa: E402
from iteration_cost import descent_pairs, fcl_timer, measure  # noqa: E402

from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.planning.control_points import attractive_control_points  # noqa: E402
from workspace_pf_planner.planning.planner import Planner  # noqa: E402


def free_configurations(world, count, rng):
    """``count`` random configurations free of collision in ``world`` (n,) each."""
    low, high = world.model.sampling_bounds()
    out = []
    while len(out) < count:
        q = rng.uniform(low, high)
        if not world.in_collision(q):
            out.append(q)
    return out


def median_iteration(world, params, configurations, repeats):
    """Median over ``repeats`` runs of the time per descent iteration [s] (iteration_cost's).

    Along 10 descents between the configurations, the goal connection apart.
    """
    pairs = descent_pairs(configurations, 10)
    return statistics.median(measure(world, params, pairs)[0] for _ in range(repeats))


def timed_plan(world, params, start, goal):
    """One plan: (wall time [s], result, FCL time [s])."""
    with fcl_timer() as fcl_calls:
        began = time.perf_counter()
        result = Planner(world, params).plan(start, goal)
        elapsed = time.perf_counter() - began
    return elapsed, result, fcl_calls.total


def obstacle_table(args):
    """Print iteration and plan time for each obstacle count."""
    model, params = robots.panda_model(), robots.panda_params()
    long_params = params.replace(time_limit=args.plan_time_limit)
    robot = RobotGeometry(model)
    start, goal, _ = robots.panda_scene()
    near = robots.near_boxes()
    configurations = free_configurations(CollisionWorld(robot, near), args.configurations,
                                         np.random.default_rng(0))
    print(f'\n## Obstacles: Panda, {len(near)} obstacles near the arm, the rest 3-8 m away\n')
    print(f'Iteration: median of {args.repeats} runs, per iteration along 10 descents between '
          f'collision-free configurations (the goal connection apart). Plan: '
          f'config/panda_scene.yaml start -> goal, config/panda.yaml with time_limit '
          f'{args.plan_time_limit:g} s, median of {args.plan_repeats} runs; '
          f'"2 s limit": the same with the YAML\'s own time_limit ({params.time_limit:g} s, '
          f'which also time-boxes shortcutting to 15 % of it), median of {args.plan_repeats}.\n')
    print('| obstacles | iteration [µs] | plan [ms] | status | iterations | FCL [ms] '
          '| 2 s limit |')
    print('|---|---|---|---|---|---|---|')
    rows = []
    worlds = [CollisionWorld(robot, near[:count] + robots.far_boxes(max(0, count - len(near))))
              for count in args.obstacles]
    # Interleaved rounds over the obstacle counts: the machine's speed drifts within
    # minutes, and so each count sees the same drift.
    pairs = descent_pairs(configurations, 10)
    iterations = [[measure(world, params, pairs)[0] for world in worlds]
                  for _ in range(args.repeats)]
    plans = [[(timed_plan(world, long_params, start, goal), timed_plan(world, params, start, goal))
              for world in worlds] for _ in range(args.plan_repeats)]
    for column, count in enumerate(args.obstacles):
        iteration = statistics.median(round_[column] for round_ in iterations)
        runs = sorted((round_[column][0] for round_ in plans), key=lambda run: run[0])
        elapsed, result, fcl_time = runs[len(runs) // 2]
        shorts = sorted((round_[column][1] for round_ in plans), key=lambda run: run[0])
        short = shorts[len(shorts) // 2][1]
        rows.append((count, iteration, elapsed))
        print(f'| {count} | {iteration * 1e6:.0f} | {elapsed * 1e3:.1f} | {result.status} | '
              f'{result.iterations} | {fcl_time * 1e3:.1f} | {short.status} '
              f'({short.planning_time * 1e3:.1f} ms) |', flush=True)
    if len(rows) > 1:
        first, last = rows[0], rows[-1]
        print(f'| ratio {last[0]}/{first[0]} | {last[1] / first[1]:.1f}x | '
              f'{last[2] / first[2]:.1f}x | | | | |')


def per_call(function, arguments, repeats):
    """Median over ``repeats`` runs of the mean time [s] of ``function(*a)`` over arguments."""
    runs = []
    for _ in range(repeats):
        began = time.perf_counter()
        for a in arguments:
            function(*a)
        runs.append((time.perf_counter() - began) / len(arguments))
    return statistics.median(runs)


def dof_table(args):
    """Print iteration, kinematics and free-space plan time for 2, 7 and 14 joints."""
    two_start, two_goal, two_obstacles = robots.two_link_scene()
    panda_start, panda_goal, panda_obstacles = robots.panda_scene()
    dual_obstacles = [o for prefix, y in zip(robots.DUAL_PREFIXES, robots.DUAL_BASE_Y)
                      for o in robots.shifted(panda_obstacles, (0.0, y, 0.0), prefix)]
    cases = [
        ('two-link (config/two_link.urdf)', robots.two_link_model(), robots.two_link_params(),
         two_obstacles, two_start, two_goal),
        ('Panda', robots.panda_model(), robots.panda_params(), panda_obstacles, panda_start,
         panda_goal),
        ('two Pandas (robots.dual_panda_urdf)', robots.dual_panda_model(),
         robots.dual_panda_params(), dual_obstacles, np.r_[panda_start, panda_start],
         np.r_[panda_goal, panda_goal]),
    ]
    print('\n## Degrees of freedom\n')
    print(f'Iteration among each robot\'s scene obstacles (two-link: config/two_link_scene.yaml;'
          f' Panda: config/panda_scene.yaml; two Pandas: that scene in front of each arm), '
          f'median of {args.repeats} runs, per iteration along 10 descents between '
          f'collision-free configurations. FK: link_pose_array on a new q each call. '
          f'Jacobians: forward kinematics cached (same q). Free-space plan: the scene\'s '
          f'start -> goal without obstacles (self-collision on), the robot\'s YAML, median '
          f'of {args.plan_repeats} runs.\n')
    print('| robot | joints | links | cover spheres | fitted spheres | iteration [µs] | FK [µs] '
          '| tip Jacobian [µs] | attractive Jacobians [µs] (points) | free-space plan [s] '
          '| status |')
    print('|---|---|---|---|---|---|---|---|---|---|---|')
    for label, model, params, obstacles, start, goal in cases:
        robot = RobotGeometry(model)
        world = CollisionWorld(robot, obstacles)
        configurations = free_configurations(world, args.configurations,
                                             np.random.default_rng(0))
        iteration = median_iteration(world, params, configurations, args.repeats)
        # Alternate between configurations so that the per-q cache of _forward never hits.
        fk = per_call(model.link_pose_array, [(q,) for q in configurations], args.repeats)
        tip = model.link_names[-1]
        for name in model.link_names:
            if model.link_moved_by_planned_joints(name):
                tip = name  # the last moved link in topological order
        points = attractive_control_points(model, params)
        q = configurations[0]
        T = model.link_pose_array(q)
        p_att = points.positions(T)
        tip_j = per_call(model.point_jacobian, [(q, tip, (0.0, 0.0, 0.1))] * 200, args.repeats)
        att_j = per_call(model.points_jacobians, [(q, points.links, p_att)] * 200,
                         args.repeats)
        free = CollisionWorld(robot, [])
        runs = sorted((timed_plan(free, params, start, goal) for _ in range(args.plan_repeats)),
                      key=lambda run: run[0])
        elapsed, result = runs[len(runs) // 2][:2]
        print(f'| {label} | {model.dof} | {len(model.link_names)} | {len(robot.cover_radii)} | '
              f'{len(robot.sphere_radii)} | {iteration * 1e6:.0f} | {fk * 1e6:.0f} | '
              f'{tip_j * 1e6:.0f} | '
              f'{att_j * 1e6:.0f} ({len(points.links)}) | {elapsed:.3f} | {result.status} |',
              flush=True)


def memory_table(args):
    """Print VmRSS after each step of building and using a 1,000-obstacle Panda world."""
    steps = [('python + numpy + fcl + numba + the package imported', robots.rss_bytes())]
    model, params = robots.panda_model(), robots.panda_params()
    steps.append(('Panda RobotModel', robots.rss_bytes()))
    robot = RobotGeometry(model)
    steps.append(('+ RobotGeometry (link meshes, convex hulls, cover and fitted spheres; '
                  'the first compiled kernels loaded)', robots.rss_bytes()))
    near = robots.near_boxes()
    world = CollisionWorld(robot, near + robots.far_boxes(args.memory_obstacles - len(near)))
    steps.append((f'+ CollisionWorld of {args.memory_obstacles} obstacles', robots.rss_bytes()))
    start, goal, _ = robots.panda_scene()
    result = Planner(world, params).plan(start, goal)
    steps.append((f'+ one plan (config/panda_scene.yaml, config/panda.yaml: {result.status})',
                  robots.rss_bytes()))
    print(f'\n## Memory: one process, Panda + {args.memory_obstacles} obstacles\n')
    print('| after | VmRSS [MiB] | increase [MiB] |')
    print('|---|---|---|')
    previous = steps[0][1]
    for label, rss in steps:
        print(f'| {label} | {rss / 2**20:.1f} | {(rss - previous) / 2**20:+.1f} |')
        previous = rss
    print(f'| peak (VmHWM) | {robots.peak_rss_bytes() / 2**20:.1f} | |', flush=True)


def main(argv=None):
    """Run the chosen tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--obstacles', type=int, nargs='+', default=[10, 100, 1000])
    parser.add_argument('--repeats', type=int, default=7,
                        help='runs of the iteration and kinematics timings; the median is shown')
    parser.add_argument('--configurations', type=int, default=200)
    parser.add_argument('--plan-repeats', type=int, default=3)
    parser.add_argument('--plan-time-limit', type=float, default=300.0,
                        help='time_limit of the timed plans [s], so that every count finishes')
    parser.add_argument('--memory-obstacles', type=int, default=1000)
    parser.add_argument('--tables', nargs='+', default=['memory', 'obstacles', 'dof'],
                        choices=['memory', 'obstacles', 'dof'])
    args = parser.parse_args(argv)
    print(f'# Scaling (pid {os.getpid()}, {os.cpu_count()} cores, load average '
          f'{" ".join(f"{x:.2f}" for x in os.getloadavg())} at start)')
    tables = {'memory': memory_table, 'obstacles': obstacle_table, 'dof': dof_table}
    for name in ('memory', 'obstacles', 'dof'):  # memory first, in a fresh process
        if name in args.tables:
            tables[name](args)
    print(f'\nload average at end: {" ".join(f"{x:.2f}" for x in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
