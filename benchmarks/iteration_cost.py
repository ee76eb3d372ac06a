# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Cost of one descent iteration on the Panda against the distance queries it needs.

One iteration is what ``Planner._descend`` does per step: the field at a configuration
(``PotentialField.evaluate``: forward kinematics, the fitted spheres' distances to the
obstacles and between links, τ and the metric, and the contact verdict, where FCL decides
the pairs the spheres cannot clear) and the metric step. Two floors are measured at the same
configurations (issue 5 asks for both when the design changes):

- the FCL floor: the time inside ``fcl.distance`` / ``fcl.collide`` of the exact nearest-point
  queries the FCL design's iteration needed (``CollisionWorld.obstacle_proximities`` and
  ``RobotGeometry.self_proximities`` on the convex hulls, as the descent called them before
  the fitted spheres), measured apart from the iteration by wrapping the FCL calls;
- the sphere floor: the time inside the two compiled sphere kernels that measure what the
  iteration measures (``kernels.sphere_obstacle_proximities`` and
  ``kernels.sphere_self_proximities``, called by ``CollisionWorld.descent_proximities`` at
  the same configuration; the iteration calls them inside its one compiled field call).

    python benchmarks/iteration_cost.py [--obstacles 10 100 1000] [--repeats 7]

Prints, per obstacle count (measured in interleaved rounds), the median iteration time, both
floors, the ratios and the FCL calls of the iteration itself; obstacles beyond the first 10
are placed out of reach (only a few are near the arm), which shows what the broad phase
culls. A last row measures iterations along real descents (10 of them, up to 200 iterations
each) among the 10 boxes; there the FCL floor profits from the distances remembered between
neighbouring configurations, as the FCL design's descent did.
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
from workspace_pf_planner.geometry import (  # noqa: E402
    CollisionWorld, Obstacle, pose_matrix, RobotGeometry)
from workspace_pf_planner.params import PlannerParameters  # noqa: E402
from workspace_pf_planner.planner import _Budget, Planner, PotentialField  # noqa: E402
from workspace_pf_planner.robot_model import RobotModel  # noqa: E402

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
    with sphere_timer() as timer:
        world.descent_proximities(q, field.influence, field.self_influence)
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


def measure(world, params, configurations, goal):
    """Medians over configurations: iteration, FCL floor, sphere floor [s], FCL calls."""
    field = PotentialField(world, params, goal)
    rows = []
    for q in configurations:
        q = q + 1e-9 * np.random.default_rng(len(rows)).standard_normal(q.shape)
        with fcl_timer() as fcl_calls:
            began = time.perf_counter()
            tau, _, metric, _ = field.evaluate(q)
            np.linalg.solve(metric + params.metric_damping * np.eye(len(q)), tau)
            iteration = time.perf_counter() - began
        rows.append((iteration, fcl_floor(world, field, q), sphere_floor(world, field, q),
                     fcl_calls.calls))
    return tuple(statistics.median(row[i] for row in rows) for i in range(4))


def measure_descents(world, params, configurations, count=10):
    """Per iteration along real descents: time, FCL floor, sphere floor [s], FCL calls.

    The FCL floor is measured afterwards at the descent's own configurations, in order, so
    its remembered distances spare calls as they did in the FCL design's descent.
    """
    planner = Planner(world, params)
    rows = []
    for k in range(count):
        start, goal = configurations[k], configurations[-1 - k]
        field = PotentialField(world, params, goal)
        budget = _Budget(params.replace(time_limit=100.0))
        with fcl_timer() as fcl_calls:
            began = time.perf_counter()
            path, _ = planner._descend(field, start, goal, budget, {}, max_iterations=200)
            elapsed = time.perf_counter() - began
        iterations = max(len(path) - 1, 1)
        floor = sum(fcl_floor(world, field, q) for q in path[:-1])
        spheres = sum(sphere_floor(world, field, q) for q in path[:-1])
        rows.append((elapsed / iterations, floor / iterations, spheres / iterations,
                     fcl_calls.calls / iterations))
    return tuple(statistics.median(row[i] for row in rows) for i in range(4))


def row(label, iteration, floor, spheres, calls, digits=0):
    """One table row: times in µs and both ratios."""
    return (f'| {label} | {iteration * 1e6:.0f} | {floor * 1e6:.0f} | {iteration / floor:.2f} | '
            f'{spheres * 1e6:.0f} | {iteration / spheres:.1f} | {calls:.{digits}f} |')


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
    print('| obstacles | iteration [µs] | FCL floor [µs] | ratio | sphere floor [µs] | ratio '
          '| FCL calls of the iteration |')
    print('|---|---|---|---|---|---|---|')
    worlds = [CollisionWorld(robot, make_obstacles(count, np.random.default_rng(1)))
              for count in args.obstacles]
    measure(worlds[0], params, configurations[:5], goal)  # load the compiled kernels
    # Rounds over all obstacle counts, not all runs of one count then the next: the
    # machine's speed drifts within minutes, and so each count sees the same drift.
    rounds = [[measure(world, params, configurations, goal) for world in worlds]
              for _ in range(args.repeats)]
    for column, count in enumerate(args.obstacles):
        runs = [round_[column] for round_ in rounds]
        print(row(count, *(statistics.median(r[i] for r in runs) for i in range(4))))
    world = CollisionWorld(robot, make_obstacles(10, np.random.default_rng(1)))
    print(row('10, along 10 descents', *measure_descents(world, params, configurations),
              digits=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
