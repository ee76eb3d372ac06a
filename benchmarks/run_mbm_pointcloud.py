# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""MotionBenchMaker as a depth camera sees it: the planner on point clouds vs exact shapes.

Each problem's boxes and cylinders are sampled at ``--spacing`` with ``--noise``, seen from
one or two viewpoints (benchmarks/cloud_scenes.py), the robot's own surface added as the
camera would see it too; the cloud goes through the node's intake (PointCloud2 bytes, voxel
filter, self filter at the start, merged boxes) and the planner plans against the boxes. The
same problem is planned against the exact shapes. Every reached path is verified against the
exact shapes (the truth, not the cloud) by run_mbm.py's IndependentVerifier.

    python benchmarks/run_mbm_pointcloud.py --per-type 6 --views 2
"""

import argparse
import json
import os
import resource
import statistics
import sys
import time

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
sys.path.insert(0, HERE)

from cloud_scenes import pointcloud2, robot_surface, scene_cloud  # noqa: E402
from pointcloud_intake import scene_viewpoints  # noqa: E402
from run_mbm import IndependentVerifier, path_length  # noqa: E402
from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.model.robot_model import RobotModel  # noqa: E402
from workspace_pf_planner.params import PlannerParameters  # noqa: E402
from workspace_pf_planner.perception.cloud_layer import (  # noqa: E402
    CloudIntake, MERGE_TOLERANCE, POINT_MARGIN)
from workspace_pf_planner.perception.pointcloud import cloud_fields  # noqa: E402
from workspace_pf_planner.planning.planner import Planner  # noqa: E402
from workspace_pf_planner.planning.warmup import load_compiled_kernels  # noqa: E402
from workspace_pf_planner.scene import load_scene, resolve_problem  # noqa: E402


def plan(robot, obstacles, params, start, goal):
    """Return the plan result and the world's build time [s]."""
    t0 = time.perf_counter()
    world = CollisionWorld(robot, obstacles)
    built = time.perf_counter() - t0
    # The reached trajectory's clearance is measured after the planning time and over every
    # box; the figures do not use it. The node builds the world per goal (world build).
    return Planner(world, params).plan(start, goal, measure_clearance=False), built


def main(argv=None):
    """Run the comparison; return an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--scenes', default=os.path.join(HERE, 'out', 'mbm_scenes'))
    parser.add_argument('--per-type', type=int, default=6)
    parser.add_argument('--types', default='')
    parser.add_argument('--params', default=os.path.join(REPO, 'config', 'panda.yaml'))
    parser.add_argument('--views', type=int, default=2, choices=(1, 2))
    parser.add_argument('--spacing', type=float, default=0.005)
    parser.add_argument('--noise', type=float, default=0.002)
    parser.add_argument('--depth-tolerance', type=float, default=0.01,
                        help='a pixel also sees the samples this far behind its nearest one '
                             '[m]: denser clouds of far surfaces (0: only the nearest)')
    parser.add_argument('--voxel-size', type=float, default=0.02)
    parser.add_argument('--padding', type=float, default=0.02)
    parser.add_argument('--point-margin', type=float, default=POINT_MARGIN,
                        help='boxes reach this far past the points they hold [m]')
    parser.add_argument('--merge-tolerance', type=float, default=MERGE_TOLERANCE,
                        help='merged boxes reach at most this far past their cells\' [m]')
    parser.add_argument('--representation', default='box', choices=('box', 'sphere'))
    parser.add_argument('--verify-step', type=float, default=0.005)
    parser.add_argument('--json', help='write every row here')
    args = parser.parse_args(argv)
    load_compiled_kernels()
    with open(os.path.join(args.scenes, 'index.json'), 'r', encoding='utf-8') as stream:
        index = json.load(stream)
    types = [t for t in index if not args.types or t in args.types.split(',')]
    params = PlannerParameters.from_yaml(args.params)
    verifier = None
    checked_pairs = None
    rows = []
    for scene_type in types:
        for relative in index[scene_type][:args.per_type]:
            path = os.path.join(args.scenes, relative)
            with open(path, 'r', encoding='utf-8') as stream:
                doc = yaml.safe_load(stream)
            scene = load_scene(path)
            model = RobotModel.from_urdf_file(scene.urdf_path, scene.package_paths)
            problem = resolve_problem(scene, model, params.planned_joints or None)
            robot = RobotGeometry(problem.model, (), params.self_collision,
                                  seed=params.random_seed, checked_pairs=checked_pairs)
            checked_pairs = robot.self_pairs
            if verifier is None:
                verifier = IndependentVerifier(scene.urdf_path, scene.package_paths,
                                               args.verify_step)
            T_links = problem.model.link_pose_array(problem.start)
            views = scene_viewpoints(doc)[:args.views]
            cloud = np.vstack([scene_cloud(doc, views, args.spacing, args.noise,
                                           depth_tolerance=args.depth_tolerance),
                               robot_surface(problem.model, T_links, args.spacing)])
            message = pointcloud2(cloud, problem.model.link_names[0])
            intake = CloudIntake(robot, args.voxel_size, args.padding,
                                 point_margin=args.point_margin,
                                 merge_tolerance=args.merge_tolerance)
            t0 = time.perf_counter()
            layer = intake.take(cloud_fields(message), np.eye(4), T_links)
            obstacles = layer.obstacles(kind=args.representation)
            taken = time.perf_counter() - t0
            for source, items in (('exact', problem.obstacles), ('cloud', obstacles)):
                result, built = plan(robot, items, params, problem.start, problem.goal)
                reached = result.status == 'reached'
                waypoints = np.asarray(result.trajectory.positions if reached
                                       else result.path, float)
                if reached and np.abs(waypoints[0] - problem.start).max() > 1e-9:
                    # The timed points begin after the start, where the arm rests first.
                    waypoints = np.vstack([problem.start, waypoints])
                verified, reason = (verifier.verify(doc, list(result.joint_names), waypoints)
                                    if reached else (False, ''))
                row = {'type': scene_type, 'scene': relative, 'source': source,
                       'status': str(result.status), 'time': result.planning_time,
                       'world_build': built, 'verified': verified, 'reason': reason,
                       'length': path_length(result.path) if reached else None,
                       'points': len(cloud), 'cells': len(layer.cells),
                       'obstacles': len(items), 'intake': taken,
                       # As run_mbm.py: a goal out of the limits is rightly refused.
                       'success': (reached and verified)
                       or result.status == 'goal_out_of_limits'}
                rows.append(row)
                print(f'{relative} {source}: {result.status} {result.planning_time * 1e3:.0f} '
                      f'ms, {len(items)} obstacles'
                      + (f', {len(cloud)} points, intake {taken * 1e3:.0f} ms'
                         if source == 'cloud' else '')
                      + (f' verify FAILED: {reason}' if reached and not verified else ''),
                      file=sys.stderr, flush=True)
    print(f'MotionBenchMaker as point clouds: {args.views} view(s), {args.spacing * 1e3:.0f} mm '
          f'sampling, {args.noise * 1e3:.0f} mm noise, depth tolerance '
          f'{args.depth_tolerance} m, voxel {args.voxel_size} m, padding '
          f'{args.padding} m, point margin {args.point_margin} m, merge tolerance '
          f'{args.merge_tolerance} m, {args.representation} obstacles, verify step '
          f'{args.verify_step}')
    print('| scene type | obstacles | success | median time [ms] | points (median) | '
          'cloud obstacles (median) | intake + obstacles [ms] | world build [ms] | '
          'verify failed |')
    print('|---|---|---|---|---|---|---|---|---|')
    for scene_type in types + ['all']:
        for source in ('exact', 'cloud'):
            mine = [r for r in rows if r['source'] == source
                    and scene_type in ('all', r['type'])]
            if not mine:
                continue
            cloud_rows = [r for r in rows if r['source'] == 'cloud'
                          and scene_type in ('all', r['type'])]
            bad = sum(1 for r in mine if r['status'] == 'reached' and not r['verified'])
            print(f'| {scene_type} | {source} | {sum(r["success"] for r in mine)}/{len(mine)} '
                  f'| {statistics.median(r["time"] * 1e3 for r in mine):.0f} | '
                  f'{statistics.median(r["points"] for r in cloud_rows):.0f} | '
                  + (f'{statistics.median(r["obstacles"] for r in cloud_rows):.0f} | '
                     f'{statistics.median(r["intake"] * 1e3 for r in cloud_rows):.1f}'
                     if source == 'cloud' else '- | -')
                  + f' | {statistics.median(r["world_build"] * 1e3 for r in mine):.1f}'
                  + f' | {bad} |')
    print(f'resident memory (max): '
          f'{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB')
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as stream:
            json.dump(rows, stream, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
