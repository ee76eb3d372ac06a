# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The time to take one point cloud: bytes to points, voxel filter, self filter, boxes.

A MotionBenchMaker scene is seen by two cameras (benchmarks/cloud_scenes.py) with the arm in
view, the cloud resampled to each size (5 % of the points NaN, organized 640 wide), sent as
PointCloud2 bytes, and taken as the node takes it (the Panda at its start configuration for
the self filter). Prints the median of each stage [ms].

    python benchmarks/pointcloud_intake.py --sizes 100000,300000 --repeat 30
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from cloud_scenes import pointcloud2, robot_surface, scene_cloud  # noqa: E402
from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.model.robot_model import RobotModel  # noqa: E402
from workspace_pf_planner.perception.cloud_layer import CloudIntake  # noqa: E402
from workspace_pf_planner.perception.pointcloud import cloud_fields  # noqa: E402


def scene_viewpoints(doc):
    """Return two camera positions looking at a scene's obstacles over the robot."""
    centres = np.array([o['position'] for o in doc['obstacles']], float)
    centre = centres.mean(axis=0)
    heading = np.arctan2(centre[1], centre[0])
    views = []
    for turn in (0.0, 0.9):
        angle = heading + np.pi + turn
        views.append([0.5 * np.cos(angle), 0.5 * np.sin(angle), 1.3])
    return views


def main(argv=None):
    """Time the intake; return an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--scene', default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), 'out', 'mbm_scenes', 'bookshelf_small',
        '0001.yaml'), help='a scene of benchmarks/mbm_to_scenes.py')
    parser.add_argument('--sizes', default='100000,300000')
    parser.add_argument('--repeat', type=int, default=30)
    parser.add_argument('--voxel-size', type=float, default=0.02)
    parser.add_argument('--padding', type=float, default=0.02)
    args = parser.parse_args(argv)
    with open(args.scene, 'r', encoding='utf-8') as stream:
        doc = yaml.safe_load(stream)
    model = RobotModel.from_urdf_file(
        doc['robot']['urdf'], doc['robot']['package_paths'], planned_joints=doc['joints'],
        held_positions=doc.get('fixed') or {})
    robot = RobotGeometry(model)
    q = np.array([doc['start'][n] for n in model.joint_names])
    intake = CloudIntake(robot, args.voxel_size, args.padding)
    T_links = model.link_pose_array(q)
    # The cameras see the arm too: the self filter has cells to remove.
    cloud = np.vstack([scene_cloud(doc, scene_viewpoints(doc)),
                       robot_surface(model, T_links, 0.005)])
    print(f'scene {os.path.basename(os.path.dirname(args.scene))}/'
          f'{os.path.basename(args.scene)}: {len(cloud)} points seen; voxel '
          f'{args.voxel_size} m, padding {args.padding} m, grid {intake.grid.shape}')
    print('| points | bytes -> x, y, z views | link poses | voxel + self filter + boxes | total | '
          'total, CPU time of this thread | cells kept | on robot | boxes |')
    print('|---|---|---|---|---|---|---|---|---|')
    rng = np.random.default_rng(0)
    for size in [int(s) for s in args.sizes.split(',')]:
        points = cloud[rng.integers(0, len(cloud), size)] + rng.normal(
            0.0, 0.002, (size, 3)).astype(np.float32)
        message = pointcloud2(points, 'panda_link0', organized_width=640, nan_fraction=0.05)
        stages = {'xyz': [], 'poses': [], 'layer': [], 'total': [], 'cpu': []}
        for _ in range(args.repeat):
            # CPU time as well: on a shared machine the wall time counts other processes.
            c0 = time.thread_time()
            t0 = time.perf_counter()
            xyz = cloud_fields(message)
            t1 = time.perf_counter()
            T_links = model.link_pose_array(q)
            t2 = time.perf_counter()
            layer = intake.take(xyz, np.eye(4), T_links)
            t3 = time.perf_counter()
            stages['cpu'].append(time.thread_time() - c0)
            stages['xyz'].append(t1 - t0)
            stages['poses'].append(t2 - t1)
            stages['layer'].append(t3 - t2)
            stages['total'].append(t3 - t0)
        median = {k: 1e3 * statistics.median(v) for k, v in stages.items()}
        print(f'| {size} | {median["xyz"]:.2f} | {median["poses"]:.2f} | '
              f'{median["layer"]:.2f} | {median["total"]:.2f} | {median["cpu"]:.2f} | '
              f'{len(layer.cells)} | '
              f'{layer.removed_on_robot} | {len(layer.box_centres)} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
