# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""MotionBenchMaker with pose goals: the tool's pose in place of each goal configuration.

Each problem's goal is replaced by the tool's pose at its goal configuration (found by
yourdfpy, not by the planner's kinematics). Three planners per problem, at one budget:

- ``pf-pose``: the potential-field planner on the pose goal (``goal_pose`` in the scene
  file; no inverse kinematics);
- ``pf-joint``: the same planner on the original joint goal (the reference time);
- ``ik+ompl``: the baseline a user would assemble: IK by damped least squares from random
  seeds (collision-checked on the exact meshes), then OMPL's RRTConnect and simplification
  to that configuration (as benchmarks/run_mbm.py runs it), in the same total budget.

A pose plan counts when it is reached and verified: the independent check of the path
(yourdfpy + FCL on the exact meshes, benchmarks/check_mbm_scenes.py, at a dense interpolation)
and the final tool pose by yourdfpy within the tolerances (1 mm, 0.01 rad by default).

    python benchmarks/mbm_to_scenes.py --per-type 15 --out benchmarks/out/mbm_scenes
    python benchmarks/run_pose_goals.py --per-type 15 --budget 2.0
    python benchmarks/generate_problems.py --robot ur5 --count 10 --seed 0 \
        --out benchmarks/out/generated_ur5
    python benchmarks/run_pose_goals.py --scenes benchmarks/out/generated_ur5 \
        --params config/ur5.yaml --tool tool0 --per-type 10 --budget 2.0

Prints a progress line per problem on stderr and a table per scene type on stdout.
"""

import argparse
import dataclasses
import os
import statistics
import sys
import time

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
sys.path.insert(0, HERE)

from run_mbm import (add_arguments, Benchmark, OmplRunner, percentile,  # noqa: E402
                     reported_waypoints)
from workspace_pf_planner.planning.pose_goal import (matrix_quaternion,  # noqa: E402
                                                     rotation_angle)

PLANNERS = ('pf-pose', 'pf-joint', 'ik+ompl')


def independent_pose(verifier, doc, names, q, link):
    """Return the link's pose (4, 4) at ``q`` by yourdfpy (the verifier's robot)."""
    cfg = dict(doc.get('fixed') or {})
    cfg.update(zip(names, (float(v) for v in q)))
    full = {name: 0.0 for name in verifier.checker.robot.actuated_joint_names}
    full.update({k: v for k, v in cfg.items() if k in full})
    verifier.checker.robot.update_cfg(full)
    return np.asarray(verifier.checker.robot.get_transform(link))


def pose_scene(doc, T, link, position_tolerance, orientation_tolerance):
    """Return the scene document with ``goal`` replaced by ``goal_pose``."""
    pose_doc = {k: v for k, v in doc.items() if k != 'goal'}
    pose_doc['goal_pose'] = {
        'link': link, 'position': [float(v) for v in T[:3, 3]],
        'orientation': [float(v) for v in matrix_quaternion(T[:3, :3])],
        'position_tolerance': position_tolerance,
        'orientation_tolerance': orientation_tolerance}
    return pose_doc


class DampedLeastSquaresIk:
    """IK by damped least squares on the tool's origin and two axis points, random seeds."""

    def __init__(self, world, link, damping=0.05, iterations=100, lever=0.1):
        """Keep the world (exact collision checks), the tool link and the solver settings."""
        self.world = world
        self.model = world.model
        self.link = self.model.link_index(link)
        self.local = np.array([[0.0, 0.0, 0.0], [lever, 0.0, 0.0], [0.0, lever, 0.0]])
        self.damping = damping
        self.iterations = iterations

    def solve(self, T_goal, rng, deadline, position_tolerance, orientation_tolerance):
        """Return a collision-free configuration at the pose and the seeds tried, or None."""
        model = self.model
        low, high = model.sampling_bounds()
        targets = self.local @ T_goal[:3, :3].T + T_goal[:3, 3]
        links = np.full(3, self.link)
        seeds = 0
        while time.perf_counter() < deadline:
            q = rng.uniform(low, high)
            seeds += 1
            for _ in range(self.iterations):
                T = model.link_pose_array(q)[self.link]
                if np.linalg.norm(T[:3, 3] - T_goal[:3, 3]) <= position_tolerance and \
                        rotation_angle(T_goal[:3, :3], T[:3, :3]) <= orientation_tolerance:
                    if not self.world.in_collision(q, exact=True):
                        return q, seeds
                    break
                p = self.local @ T[:3, :3].T + T[:3, 3]
                J = model.points_jacobians(q, links, p).reshape(-1, model.dof)
                error = (targets - p).reshape(-1)
                step = J.T @ np.linalg.solve(J @ J.T + self.damping ** 2 * np.eye(len(error)),
                                             error)
                q = np.clip(q + step, model.lower_limits, model.upper_limits)
                if time.perf_counter() > deadline:
                    break
        return None, seeds


def run_baseline(scene, T_goal, link, budget, ompl, rng, tolerances):
    """Return the result document of IK then RRTConnect, in ``budget`` seconds in all."""
    problem, world = ompl.world(scene)
    began = time.perf_counter()
    ik = DampedLeastSquaresIk(world, link)
    q_goal, seeds = ik.solve(T_goal, rng, began + budget, *tolerances)
    ik_time = time.perf_counter() - began
    names = list(problem.model.joint_names)
    if q_goal is None:
        return {'status': 'ik_failed', 'joint_names': names, 'path': [],
                'planning_time': ik_time, 'ik_time': ik_time, 'seeds': seeds}
    goal_scene = dataclasses.replace(scene, goal=dict(zip(names, q_goal)))
    result = ompl.run(goal_scene, max(budget - ik_time, 1e-3))
    result['planning_time'] += ik_time
    result['ik_time'] = ik_time
    result['seeds'] = seeds
    return result


def main(argv=None):
    """Run the comparison; returns an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    add_arguments(parser)
    parser.add_argument('--only', default='',
                        help='comma-separated scene files (as in index.json) to run alone')
    parser.add_argument('--tool', '--link', dest='link', default='panda_hand_tcp',
                        help='the tool link (tool0 for config/ur5.yaml, link_eef for '
                        'config/xarm7.yaml)')
    parser.add_argument('--position-tolerance', type=float, default=1e-3)
    parser.add_argument('--orientation-tolerance', type=float, default=0.01)
    parser.add_argument('--planners', default=','.join(PLANNERS))
    args = parser.parse_args(argv)
    bench = Benchmark(args, 'pose_goals_', args.only)
    planners = args.planners.split(',')
    ompl = OmplRunner(args.budget, 0.02) if 'ik+ompl' in planners else None
    rng = np.random.default_rng(0)
    tolerances = (args.position_tolerance, args.orientation_tolerance)
    pose_path = os.path.join(bench.workdir, 'pose_scene.yaml')
    rows = []
    for scene_type, relative, scene_path, doc, scene in bench:
        verifier = bench.verifier
        names = list(scene.joints)
        T_goal = independent_pose(verifier, doc, names, [doc['goal'][n] for n in names],
                                  args.link)
        with open(pose_path, 'w', encoding='utf-8') as stream:
            yaml.safe_dump(pose_scene(doc, T_goal, args.link, *tolerances), stream)
        for planner in planners:
            if planner == 'pf-pose':
                result = bench.run_pf(pose_path)
            elif planner == 'pf-joint':
                result = bench.run_pf(scene_path)
            else:
                result = run_baseline(scene, T_goal, args.link, args.budget, ompl, rng,
                                      tolerances)
            # A pose plan's path is checked to its own end; the pose check below says
            # whether that end is at the pose.
            check_doc = doc
            if planner != 'pf-joint' and result['status'] == 'reached':
                end = reported_waypoints(doc, result)[-1]
                check_doc = dict(doc, goal=dict(zip(result['joint_names'], end)))
            waypoints, reached, verified, reason = bench.check(check_doc, result)
            position_error = angle = float('nan')
            if reached:
                T_end = independent_pose(verifier, doc, result['joint_names'],
                                         waypoints[-1], args.link)
                position_error = float(np.linalg.norm(T_end[:3, 3] - T_goal[:3, 3]))
                angle = rotation_angle(T_goal[:3, :3], T_end[:3, :3])
                if planner != 'pf-joint' and verified and (
                        position_error > tolerances[0] + 1e-9 or
                        angle > tolerances[1] + 1e-9):
                    verified, reason = False, (f'pose missed by {position_error * 1e3:.3f} '
                                               f'mm, {angle:.4f} rad')
            rows.append({'type': scene_type, 'scene': relative, 'planner': planner,
                         'status': result['status'], 'time': result['planning_time'],
                         'verified': verified, 'reason': reason,
                         'success': reached and verified,
                         'position_error': position_error, 'orientation_error': angle,
                         'ik_time': result.get('ik_time')})
            bench.progress(relative, planner, result, reached, verified, reason)
    tolerance_words = f'{tolerances[0] * 1e3:g} mm, {tolerances[1]:g} rad'
    print(f'MotionBenchMaker pose goals ({args.link}, {tolerance_words}), {args.per_type} '
          f'problems per type, budget {args.budget} s, verify step {args.verify_step} rad')
    print('| scene type | planner | success | median time [ms] | p95 time [ms] | '
          'median pose error [mm / mrad] | reported but failed verification |')
    print('|---|---|---|---|---|---|---|')
    for scene_type, planner, mine in bench.groups(rows, planners):
        times = [r['time'] * 1e3 for r in mine]
        good = [r for r in mine if r['success']]
        errors = (f'{statistics.median(r["position_error"] for r in good) * 1e3:.3f} / '
                  f'{statistics.median(r["orientation_error"] for r in good) * 1e3:.2f}'
                  if good else '-')
        bad = sum(1 for r in mine if r['status'] == 'reached' and not r['verified'])
        print(f'| {scene_type} | {planner} | {len(good)}/{len(mine)} | '
              f'{statistics.median(times):.0f} | {percentile(times, 0.95):.0f} | '
              f'{errors} | {bad} |')
    pose = [r['time'] for r in rows if r['planner'] == 'pf-pose']
    joint = [r['time'] for r in rows if r['planner'] == 'pf-joint']
    if pose and joint:
        ratio = statistics.median(pose) / statistics.median(joint)
        print(f'\nmedian planning time, pose / joint goals: {ratio:.2f}')
    bench.write_json(rows)
    return 0


if __name__ == '__main__':
    sys.exit(main())
