# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Rest-to-rest timing against the smooth, jerk-limited, verified one, on the planner's paths.

    python benchmarks/trajectory_timing.py [--jerk 40] [--max-deviation 0.1] [--check samples]
    python benchmarks/mbm_to_scenes.py --out benchmarks/out/mbm_scenes --per-type 3
    python benchmarks/trajectory_timing.py --mbm benchmarks/out/mbm_scenes --per-type 3

For each scene (the Panda scene of config/ and the MotionBenchMaker cage of test/data, both
with config/panda.yaml; the two-link scene with config/two_link.yaml) the planner plans as the
offline command does; its verified path is then timed three ways: rest to rest at every
waypoint (``planning.timing.time_parameterize``, what the node published before 0.1.0), smooth
(``execution.timing.smooth_trajectory``, within per-joint velocity, acceleration and
``--jerk`` limits, verified as the controller interpolates it) and toppra's time-optimal on
the smooth one's blended geometry without a jerk limit (the reference). Printed: the three
durations, peak jerk per joint over its limit (finite differences of the executed spline at
1 ms), interior stops, the largest joint-space deviation from the path, verifications run
and samples checked, an independent exact check of the executed motion every 2 ms, and the
smoothing time (with its verification, and the timing alone).

``--check samples`` verifies the exact meshes at configurations whose robot points move at
most ``collision_resolution`` apart (joint step = resolution / sum of the lever arms);
``--check motions`` runs the planner's rigorous check of the straight motion between
consecutive samples 0.01 rad apart.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

from workspace_pf_planner.execution.limits import JointLimits
from workspace_pf_planner.execution.timing import (
    count_stops, smooth_trajectory, time_optimal_duration)
from workspace_pf_planner.collision.robot_geometry import RobotGeometry
from workspace_pf_planner.collision.world import CollisionWorld
from workspace_pf_planner.model.srdf import parse_srdf_disabled_pairs
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.planner import Planner
from workspace_pf_planner.planning.warmup import load_compiled_kernels
from workspace_pf_planner.planning.timing import time_parameterize
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.scene import load_scene, resolve_problem

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from robots import CONFIG, PANDA_URDF, REPO, SHARE  # noqa: E402

SCENES = (
    ('panda_scene', os.path.join(CONFIG, 'panda_scene.yaml'), os.path.join(CONFIG, 'panda.yaml')),
    ('cage', os.path.join(REPO, 'test', 'data', 'cage_scene.yaml'),
     os.path.join(CONFIG, 'panda.yaml')),
    ('two_link_scene', os.path.join(CONFIG, 'two_link_scene.yaml'),
     os.path.join(CONFIG, 'two_link.yaml')),
)


def _planner(scene_path, params_path):
    """Build the planner as the offline command does; return it and the problem."""
    params = PlannerParameters.from_yaml(params_path)
    scene = load_scene(scene_path)
    urdf = scene.urdf_path or params.urdf_path or PANDA_URDF
    model = RobotModel.from_urdf_file(urdf, (SHARE,) + tuple(scene.package_paths))
    problem = resolve_problem(scene, model, params.planned_joints or None)
    disabled = parse_srdf_disabled_pairs(problem.srdf_text) if problem.srdf_text else ()
    robot = RobotGeometry(problem.model, disabled, params.self_collision,
                          seed=params.random_seed)
    return Planner(CollisionWorld(robot, problem.obstacles), params), problem


def _checker(planner, mode, path):
    """Return the verification callable of the motion along ``path`` and its joint step."""
    world = planner.world
    if mode == 'samples':
        step = planner.params.collision_resolution / float(planner.motion.lever_arms.sum())
        return (lambda Q: world.first_collision(Q, exact=True)), step
    return planner.motion.executed_check(path), 0.01  # the planner's own check


def measure(name, planner, problem, args, quiet=False):
    """Plan one problem, time its path both ways; print and return the figures (or None)."""
    result = planner.plan(problem.start, problem.goal)
    if not result.reached:
        print(f'{name}: not reached ({result.status})')
        return None
    params, model = planner.params, planner.model
    limits = JointLimits.from_parameters(model.velocity_limits, params.velocity_scaling,
                                         params.acceleration_limit, args.jerk)
    check, step = _checker(planner, args.check, result.path)
    checked = []

    def counted(Q):
        checked.append(len(Q))
        return check(Q)
    begin = time.perf_counter()
    smooth_trajectory(result.path, limits, lambda Q: -1, max_step=step,
                      max_deviation=args.max_deviation)
    timing_only = time.perf_counter() - begin
    begin = time.perf_counter()
    smooth = smooth_trajectory(result.path, limits, counted, max_step=step,
                               max_deviation=args.max_deviation)
    smoothing = time.perf_counter() - begin
    reference = time_optimal_duration(result.path, smooth.blend_radii, limits)
    ts = np.arange(0.0, smooth.duration + 0.05, 1e-3)
    q, v, a = smooth.trajectory.sample_many(ts, smooth.start)
    jerk = np.abs(np.diff(a, axis=0)).max(axis=0) / 1e-3
    independent = planner.world.first_collision(q[::2], exact=True)
    begin = time.perf_counter()
    rest = time_parameterize(result.path, model.velocity_limits * params.velocity_scaling,
                             params.acceleration_limit, params.trajectory_sample_time).duration
    rest_timing = time.perf_counter() - begin
    # The plan timed its path as the node publishes it; rest to rest in its place instead:
    planning_rest = result.planning_time - smoothing + rest_timing
    figures = dict(rest=rest, smooth=smooth.duration, toppra=reference,
                   jerk=float((jerk / limits.jerk).max()), stops=count_stops(v),
                   velocity=float((np.abs(v).max(axis=0) / limits.velocity).max()),
                   acceleration=float((np.abs(a).max(axis=0) / limits.acceleration).max()),
                   rests=len(smooth.rests), free=independent < 0,
                   planning=result.planning_time, smoothing=smoothing, timing=timing_only,
                   planning_rest=planning_rest,
                   deviation=smooth.max_deviation, waypoints=len(result.path))
    if quiet:
        return figures
    print(f'{name}: {len(result.path)} waypoints, planning {result.planning_time * 1e3:.0f}'
          f' ms, smoothing {smoothing * 1e3:.0f} ms (timing alone {timing_only * 1e3:.0f} ms;'
          f' {smooth.attempts} verifications, {sum(checked)} of {len(smooth.samples)} '
          f'samples off the path checked, check {args.check}, step {step:.4f} rad)')
    print(f'  duration rest-to-rest {rest:.3f} s, smooth {smooth.duration:.3f} s '
          f'({smooth.duration / rest:.2f} x), toppra {reference:.3f} s (smooth '
          f'{smooth.duration / reference:.2f} x); {len(smooth.trajectory.times)} points')
    print(f'  peak jerk / limit per joint {jerk / limits.jerk}; peak |a| / limit '
          f'{np.abs(a).max(axis=0) / limits.acceleration}')
    print(f'  interior stops {count_stops(v)} (rests at waypoints {list(smooth.rests)}), '
          f'max deviation {smooth.max_deviation:.4f} rad, executed motion every 2 ms '
          f'{"free" if independent < 0 else "IN CONTACT at %d" % independent}')
    return figures


def _summary(rows):
    """Print medians and 95th percentiles over the problems."""
    def stat(values):
        return f'median {np.median(values):.3f}, p95 {np.percentile(values, 95):.3f}'
    rows = [row for row in rows if row is not None]
    print(f'{len(rows)} reached')
    print(f'  smooth / rest-to-rest: {stat([r["smooth"] / r["rest"] for r in rows])}')
    print(f'  smooth / toppra: {stat([r["smooth"] / r["toppra"] for r in rows])}')
    print(f'  peak jerk / limit (worst joint): {stat([r["jerk"] for r in rows])}, max '
          f'{max(r["jerk"] for r in rows):.3f}')
    print(f'  peak velocity / limit (worst joint, every 1 ms): max '
          f'{max(r["velocity"] for r in rows):.4f}; peak acceleration / limit: max '
          f'{max(r["acceleration"] for r in rows):.4f}')
    print(f'  interior stops {sum(r["stops"] for r in rows)}, rests at waypoints '
          f'{sum(r["rests"] for r in rows)}, executed motions in contact '
          f'{sum(not r["free"] for r in rows)}')
    print(f'  planning [ms]: {stat([r["planning"] * 1e3 for r in rows])}; smoothing with '
          f'verification [ms]: {stat([r["smoothing"] * 1e3 for r in rows])}; timing alone '
          f'[ms]: {stat([r["timing"] * 1e3 for r in rows])}')
    smooth = np.median([r['planning'] for r in rows])
    rest = np.median([r['planning_rest'] for r in rows])
    print(f'  planning with smoothing / with rest-to-rest timing, medians: {smooth / rest:.3f} '
          f'({smooth * 1e3:.0f} / {rest * 1e3:.0f} ms)')


def main():
    """Plan each scene and print the timing comparison."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--jerk', type=float, default=40.0, help='jerk limit [rad/s^3]')
    parser.add_argument('--max-deviation', type=float,
                        default=PlannerParameters().blend_deviation, help='blend bound [rad]')
    parser.add_argument('--check', choices=('samples', 'motions'), default='samples')
    parser.add_argument('--mbm', help='directory of benchmarks/mbm_to_scenes.py output: '
                        'time its problems (with config/panda.yaml) and print a summary')
    parser.add_argument('--per-type', type=int, default=3, help='problems per MBM scene type')
    args = parser.parse_args()
    np.set_printoptions(precision=2, suppress=True, linewidth=120)
    load_compiled_kernels()  # compiling inside the first plan would use up its budget
    if args.mbm:
        with open(os.path.join(args.mbm, 'index.json'), encoding='utf-8') as stream:
            index = json.load(stream)
        rows = []
        for scene_type, scenes in index.items():
            for relative in scenes[:args.per_type]:
                planner, problem = _planner(os.path.join(args.mbm, relative),
                                            os.path.join(CONFIG, 'panda.yaml'))
                rows.append(measure(relative, planner, problem, args, quiet=True))
        _summary(rows)
        return
    for name, scene_path, params_path in SCENES:
        planner, problem = _planner(scene_path, params_path)
        measure(name, planner, problem, args)


if __name__ == '__main__':
    main()
