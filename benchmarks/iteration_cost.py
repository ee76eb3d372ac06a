# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Cost of one descent iteration on the Panda against the distance queries it needs.

An iteration is one step of ``planning.descent.descend``, measured along real descents (10 by
default, from random collision-free configurations to others, up to 200 iterations each):
the compiled loop (``kernels.descend``: the damped step, forward kinematics at the
candidate, the fitted spheres' distances to the obstacles and between links, τ and the
metric) with its returns to Python (FCL's verdict on the pairs the spheres cannot clear,
every 100 steps the budget). The straight move to the goal that ends a descent (a motion
check, ``MotionChecker.search_motion_valid``) is timed apart and shown beside. Two floors are
measured at the descents' configurations (issue 5 asks for both when the design changes):

- the FCL floor: the time inside ``fcl.distance`` / ``fcl.collide`` of the exact nearest-point
  queries the FCL design's iteration needed (``CollisionWorld.obstacle_proximities`` and
  ``RobotGeometry.self_proximities`` on the convex hulls, as the descent called them before
  the fitted spheres), at the descent's configurations in order, so that the distances it
  remembers between neighbouring configurations spare calls as they did;
- the sphere floor: the time of the two compiled sphere kernels that measure what the
  iteration measures, each called from Python (``kernels.sphere_obstacle_proximities`` and
  ``kernels.sphere_self_proximities``, called on the world's kernel arrays); the
  compiled descent calls them inside its loop, without the cost of a call from Python.

    python benchmarks/iteration_cost.py [--obstacles 10 100 1000] [--repeats 7]
                                        [--descents 10]

Prints, per obstacle count (measured in interleaved rounds), the median over the descents
of the time per iteration, both floors, the ratios, the FCL calls per iteration, and the
time per iteration with the goal connection counted in, with its ratios; obstacles beyond
the first 10 are placed out of reach (only a few are near the arm), which shows what the
broad phase culls.
"""

import argparse
import os
import statistics
import sys
import sysconfig
import time

import fcl
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from workspace_pf_planner import kernels  # noqa: E402
from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.shapes import Obstacle  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.model.transforms import pose_matrix  # noqa: E402
from workspace_pf_planner.params import PlannerParameters  # noqa: E402
from workspace_pf_planner.planning.budget import Budget  # noqa: E402
from workspace_pf_planner.planning.descent import descend  # noqa: E402
from workspace_pf_planner.planning.field import PotentialField  # noqa: E402
from workspace_pf_planner.planning.motion_check import MotionChecker  # noqa: E402
from workspace_pf_planner.model.robot_model import RobotModel  # noqa: E402

SHARE = os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix', 'share')
PANDA = os.path.join(SHARE, 'example-robot-data', 'robots', 'panda_description', 'urdf',
                     'panda.urdf')


class Timer:
    """Wraps functions of a module to add up the time spent inside them, and their calls."""

    def __init__(self, module, names):
        """Keep the originals of ``module``'s functions ``names``."""
        self.total = 0.0
        self.calls = 0
        self._module = module
        self._originals = {name: getattr(module, name) for name in names}

    def __enter__(self):
        """Install the timing wrappers."""
        def timed(function):
            def wrapper(*args, **kwargs):
                began = time.perf_counter()
                try:
                    return function(*args, **kwargs)
                finally:
                    self.total += time.perf_counter() - began
                    self.calls += 1
            return wrapper
        for name, function in self._originals.items():
            setattr(self._module, name, timed(function))
        return self

    def __exit__(self, *exc):
        """Restore the originals."""
        for name, function in self._originals.items():
            setattr(self._module, name, function)


def fcl_timer():
    """A Timer of the FCL distance and collision queries."""
    return Timer(fcl, ('distance', 'collide'))


def sphere_timer():
    """A Timer of the descent's two sphere kernels."""
    return Timer(kernels, ('sphere_obstacle_proximities', 'sphere_self_proximities'))


def fcl_floor(world, field, q):
    """Time [s] inside FCL of the exact nearest-point queries the FCL design needed at q."""
    with fcl_timer() as timer:
        world.obstacle_proximities(q, field.influence)
        world.robot.self_proximities(q, field.self_influence)
    return timer.total


def sphere_floor(world, field, q):
    """Time [s] inside the sphere kernels measuring the iteration's distances at q."""
    robot = world.robot
    T_links = robot.pose(q)
    spheres, links = world.kernel_spheres, len(world.model.link_names)
    with sphere_timer() as timer:
        kernels.sphere_obstacle_proximities(
            T_links, spheres, world.kernel_obstacles, world.broad_phase.grid,
            np.asarray(field.influence, float)[world.active_obstacles])
        if robot.self_collision:
            kernels.sphere_self_proximities(
                T_links, spheres, True, float(field.self_influence), links)
    return timer.total


def make_obstacles(count, rng):
    """10 boxes around the arm's workspace, the rest far away (out of any influence)."""
    obstacles = []
    for i in range(count):
        if i < 10:
            angle = 2 * np.pi * i / 10
            position = [0.55 * np.cos(angle), 0.55 * np.sin(angle), 0.2 + 0.06 * i]
        else:
            position = rng.uniform([3, -5, 0], [8, 5, 2])
        obstacles.append(Obstacle(f'box{i}', 'box', pose_matrix(position),
                                  size=(0.1, 0.1, 0.1)))
    return obstacles


def measure(world, params, pairs, max_iterations=200):
    """Per iteration along descents between (start, goal) pairs, medians over the descents.

    Returns the time per iteration of the steps and of the whole descent (with the goal
    connection), the FCL floor and the sphere floor [s], and the FCL calls per iteration
    (verdicts and goal connection).
    """
    motion = MotionChecker(world, params)
    rows = []
    for start, goal in pairs:
        field = PotentialField(world, params, goal)
        budget = Budget(params.replace(time_limit=100.0))
        with fcl_timer() as fcl_calls, \
                Timer(MotionChecker, ('search_motion_valid',)) as connection:
            began = time.perf_counter()
            path, _ = descend(field, start, goal, budget, motion, max_iterations=max_iterations)
            elapsed = time.perf_counter() - began
        iterations = max(len(path) - 1, 1)
        floor = sum(fcl_floor(world, field, q) for q in path[:-1])
        spheres = sum(sphere_floor(world, field, q) for q in path[:-1])
        rows.append(((elapsed - connection.total) / iterations, elapsed / iterations,
                     floor / iterations, spheres / iterations, fcl_calls.calls / iterations))
    return tuple(statistics.median(row[i] for row in rows) for i in range(5))


def row(label, iteration, whole, floor, spheres, calls):
    """One table row: times in µs and the ratios."""
    return (f'| {label} | {iteration * 1e6:.0f} | {floor * 1e6:.0f} | {iteration / floor:.2f} | '
            f'{spheres * 1e6:.0f} | {iteration / spheres:.2f} | {calls:.2f} | '
            f'{whole * 1e6:.0f} | {whole / floor:.2f} | {whole / spheres:.2f} |')


def descent_pairs(configurations, count):
    """``count`` (start, goal) pairs: the first configurations to the last ones."""
    return [(configurations[k], configurations[-1 - k]) for k in range(count)]


def main(argv=None):
    """Run the benchmark and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--obstacles', type=int, nargs='+', default=[10, 100, 1000])
    parser.add_argument('--repeats', type=int, default=7, help='runs; the median is shown')
    parser.add_argument('--descents', type=int, default=10)
    args = parser.parse_args(argv)
    joints = [f'panda_joint{i}' for i in range(1, 8)]
    model = RobotModel.from_urdf_file(PANDA, [SHARE], joints, {'panda_finger_joint1': 0.04})
    robot = RobotGeometry(model)
    params = PlannerParameters.from_yaml(os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config', 'panda.yaml'))
    rng = np.random.default_rng(0)
    low, high = model.sampling_bounds()
    configurations = []
    base = make_obstacles(10, rng)
    probe = CollisionWorld(robot, base)
    while len(configurations) < 2 * args.descents:
        q = rng.uniform(low, high)
        if not probe.in_collision(q):
            configurations.append(q)
    print(f'Panda, {args.descents} descents between collision-free configurations (up to 200 '
          f'iterations each), median over the descents, median of {args.repeats} runs')
    print('| obstacles | iteration [µs] | FCL floor [µs] | ratio | sphere floor [µs] | ratio '
          '| FCL calls per iteration | with the goal connection [µs] | ratio to the FCL floor '
          '| to the sphere floor |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    worlds = [CollisionWorld(robot, make_obstacles(count, np.random.default_rng(1)))
              for count in args.obstacles]
    pairs = descent_pairs(configurations, args.descents)
    measure(worlds[0], params, pairs[:2])  # load the compiled kernels
    # Rounds over all obstacle counts, not all runs of one count then the next: the
    # machine's speed drifts within minutes, and so each count sees the same drift.
    rounds = [[measure(world, params, pairs) for world in worlds] for _ in range(args.repeats)]
    for column, count in enumerate(args.obstacles):
        runs = [round_[column] for round_ in rounds]
        print(row(count, *(statistics.median(r[i] for r in runs) for i in range(5))))
    return 0


if __name__ == '__main__':
    sys.exit(main())
