# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Cost of one descent iteration on the Panda against the FCL queries it needs.

One iteration is what ``Planner._descend`` does per step: the field at a configuration
(``PotentialField.evaluate``: forward kinematics, broad phase, FCL nearest points for the
floating repulsive points and self-proximities, point Jacobians, τ, and the contact verdict
that serves as the step's collision check) and the metric step. The FCL floor is the time
spent inside the ``fcl.distance`` / ``fcl.collide`` calls of that same iteration, measured by
wrapping them.

    python benchmarks/iteration_cost.py [--obstacles 10 100 1000] [--repeats 7]

Prints, per obstacle count (measured in interleaved rounds), the median iteration time, the
median FCL time of an iteration, and their ratio; obstacles beyond the first 10 are placed out
of reach (only a few are near the arm), which shows what the broad phase culls. A last row
measures iterations along real descents (10 of them, up to 200 iterations each) among the 10
boxes: there a configuration's measured distances spare FCL calls at the next ones.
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

from workspace_pf_planner.geometry import (  # noqa: E402
    CollisionWorld, Obstacle, pose_matrix, RobotGeometry)
from workspace_pf_planner.params import PlannerParameters  # noqa: E402
from workspace_pf_planner.planner import _Budget, Planner, PotentialField  # noqa: E402
from workspace_pf_planner.robot_model import RobotModel  # noqa: E402

SHARE = os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix', 'share')
PANDA = os.path.join(SHARE, 'example-robot-data', 'robots', 'panda_description', 'urdf',
                     'panda.urdf')


class FclTimer:
    """Wraps fcl.distance and fcl.collide to add up the time spent inside them."""

    def __init__(self):
        """Keep the originals."""
        self.total = 0.0
        self.calls = 0
        self._distance, self._collide = fcl.distance, fcl.collide

    def __enter__(self):
        """Install the timing wrappers."""
        def timed(function):
            def wrapper(*args):
                began = time.perf_counter()
                try:
                    return function(*args)
                finally:
                    self.total += time.perf_counter() - began
                    self.calls += 1
            return wrapper
        fcl.distance, fcl.collide = timed(self._distance), timed(self._collide)
        return self

    def __exit__(self, *exc):
        """Restore the originals."""
        fcl.distance, fcl.collide = self._distance, self._collide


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


def measure(world, params, configurations, goal):
    """Median iteration time and median FCL time per iteration [s], and FCL calls."""
    field = PotentialField(world, params, goal)
    iteration, floor, calls = [], [], []
    for q in configurations:
        q = q + 1e-9 * np.random.default_rng(len(iteration)).standard_normal(q.shape)
        with FclTimer() as timer:
            began = time.perf_counter()
            tau, _, metric, _ = field.evaluate(q)
            np.linalg.solve(metric + params.metric_damping * np.eye(len(q)), tau)
            iteration.append(time.perf_counter() - began)
        floor.append(timer.total)
        calls.append(timer.calls)
    return statistics.median(iteration), statistics.median(floor), statistics.median(calls)


def measure_descents(world, params, configurations, count=10):
    """Per iteration along real descents: median time, FCL time and calls per iteration.

    Consecutive iterations share what one configuration tells about the next (remembered
    distances skip pairs that cannot be within the influence distance), which independent
    configurations do not show.
    """
    planner = Planner(world, params)
    rows = []
    for k in range(count):
        start, goal = configurations[k], configurations[-1 - k]
        field = PotentialField(world, params, goal)
        budget = _Budget(params.replace(time_limit=100.0))
        with FclTimer() as timer:
            began = time.perf_counter()
            path, _ = planner._descend(field, start, goal, budget, {}, max_iterations=200)
            elapsed = time.perf_counter() - began
        iterations = max(len(path) - 1, 1)
        rows.append((elapsed / iterations, timer.total / iterations, timer.calls / iterations))
    return tuple(statistics.median(r[i] for r in rows) for i in range(3))


def main(argv=None):
    """Run the benchmark and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--obstacles', type=int, nargs='+', default=[10, 100, 1000])
    parser.add_argument('--repeats', type=int, default=7, help='runs; the median is shown')
    parser.add_argument('--configurations', type=int, default=200)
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
    while len(configurations) < args.configurations:
        q = rng.uniform(low, high)
        if not probe.in_collision(q):
            configurations.append(q)
    goal = configurations[-1]
    print(f'Panda, {args.configurations} collision-free configurations, median of '
          f'{args.repeats} runs')
    print('| obstacles | iteration [µs] | FCL queries [µs] | ratio | FCL calls |')
    print('|---|---|---|---|---|')
    worlds = [CollisionWorld(robot, make_obstacles(count, np.random.default_rng(1)))
              for count in args.obstacles]
    # Rounds over all obstacle counts, not all runs of one count then the next: the
    # machine's speed drifts within minutes, and so each count sees the same drift.
    rounds = [[measure(world, params, configurations, goal) for world in worlds]
              for _ in range(args.repeats)]
    for column, count in enumerate(args.obstacles):
        runs = [round_[column] for round_ in rounds]
        iteration = statistics.median(r[0] for r in runs)
        floor = statistics.median(r[1] for r in runs)
        calls = statistics.median(r[2] for r in runs)
        print(f'| {count} | {iteration * 1e6:.0f} | {floor * 1e6:.0f} | '
              f'{iteration / floor if floor else float("inf"):.2f} | {calls:.0f} |')
    world = CollisionWorld(robot, make_obstacles(10, np.random.default_rng(1)))
    iteration, floor, calls = measure_descents(world, params, configurations)
    print(f'| 10, along 10 descents | {iteration * 1e6:.0f} | {floor * 1e6:.0f} | '
          f'{iteration / floor if floor else float("inf"):.2f} | {calls:.1f} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
