# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Generate random, non-trivial planning problems for example-robot-data arms.

Each problem (a scene file in ``docs/SCENE_FORMAT.md``) has a table just below the robot's
base and 4-8 random boxes and cylinders within 0.3-0.8 m of the base axis, clear of the base
link. Start and goal are sampled within the URDF limits (±2π ranges clipped to ±π), both free
of collision and self-collision with at least 1 cm obstacle clearance, at least 1.5 rad apart,
and the straight joint-space motion between them collides, so no problem is trivial. Checks
use this package's CollisionWorld on the exact link meshes. Seeded and reproducible.

    python benchmarks/generate_problems.py --robot ur5 --count 10 --seed 0
        --out benchmarks/out/generated_ur5

Writes ``DIR/<robot>_generated/NNNN.yaml`` and ``DIR/index.json``
(``{"<robot>_generated": [relative paths]}``), the layout benchmarks/run_mbm.py reads.
The Panda (``--robot panda``, example-robot-data's panda.urdf) plans its 7 arm joints; its
fingers are held open (written to the scene's ``fixed``).
"""

import argparse
import json
import math
import os
import sys
import sysconfig

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.shapes import Obstacle  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.model.transforms import pose_matrix  # noqa: E402
from workspace_pf_planner.model.robot_model import RobotModel  # noqa: E402

SHARE = os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix', 'share')
ROBOTS_DIR = os.path.join(SHARE, 'example-robot-data', 'robots')
# robot: (URDF below ROBOTS_DIR, planned joints, held joints and their positions)
ROBOTS = {
    'ur5': ('ur_description/urdf/ur5_robot.urdf',
            ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
             'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint'], {}),
    'xarm7': ('xarm_description/urdf/xarm7.urdf', [f'joint{i}' for i in range(1, 8)], {}),
    # panda_finger_joint2 mimics joint1: only the master is held.
    'panda': ('panda_description/urdf/panda.urdf', [f'panda_joint{i}' for i in range(1, 8)],
              {'panda_finger_joint1': 0.04}),
}
TABLE_TOP = -0.02          # table surface below the base link (whose mesh starts at z >= -3 mm)
MIN_CLEARANCE = 0.01       # start/goal clearance to every obstacle [m]
MIN_SEPARATION = 1.5       # joint-space distance between start and goal [rad]
BASE_CLEARANCE = 0.05      # obstacle-to-base-link distance [m]
MOTION_STEP = 0.01         # joint step of the straight-motion check [rad]
PAIR_TRIES = 400           # start/goal draws per obstacle layout
LAYOUT_TRIES = 50          # obstacle layouts per problem


def random_obstacles(rng, count):
    """``count`` random boxes/cylinders in the workspace (scene-file dicts), plus the table."""
    obstacles = [{'name': 'table', 'type': 'box', 'size': [1.6, 1.6, 0.05],
                  'position': [0.0, 0.0, TABLE_TOP - 0.025], 'orientation': [0, 0, 0, 1]}]
    for k in range(count):
        radius = rng.uniform(0.3, 0.8)
        angle = rng.uniform(-math.pi, math.pi)
        yaw = rng.uniform(-math.pi, math.pi)
        quat = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
        if rng.random() < 0.6:
            size = [float(v) for v in rng.uniform(0.04, 0.25, 3)]
            height = size[2]
            entry = {'name': f'box{k}', 'type': 'box', 'size': size}
        else:
            entry = {'name': f'cylinder{k}', 'type': 'cylinder',
                     'radius': float(rng.uniform(0.02, 0.07)),
                     'length': float(rng.uniform(0.1, 0.4))}
            height = entry['length']
        # Half rest on the table, half float up to 0.8 m above it.
        z = TABLE_TOP + height / 2 + (0.0 if rng.random() < 0.5 else rng.uniform(0.05, 0.8))
        entry['position'] = [radius * math.cos(angle), radius * math.sin(angle), float(z)]
        entry['orientation'] = quat
        obstacles.append(entry)
    return obstacles


def to_obstacle(entry):
    """The planner's Obstacle of a scene-file obstacle dict."""
    x, y, z, w = entry['orientation']
    pose = pose_matrix(entry['position'], (x, y, z, w))
    if entry['type'] == 'box':
        return Obstacle(entry['name'], 'box', pose, size=tuple(entry['size']))
    return Obstacle(entry['name'], 'cylinder', pose, radius=entry['radius'],
                    length=entry['length'])


def base_clearance(geometry, obstacle, q0):
    """Distance from the links no planned joint moves to one obstacle [m]."""
    model = geometry.model
    world = CollisionWorld(geometry, [obstacle])
    static = [model.link_index(e.link) for e in model.collision_elements
              if not model.link_moved_by_planned_joints(e.link)]
    best = math.inf
    world.robot.pose(q0)
    for e, element in enumerate(geometry.elements):
        if element.link in static:
            best = min(best, world.element_obstacle_nearest(e, 0, True)[0])
    return best


def straight_motion_collides(world, a, b):
    """True when the straight joint-space motion a -> b touches something."""
    count = max(2, int(math.ceil(np.abs(b - a).max() / MOTION_STEP)) + 1)
    path = a + (b - a) * np.linspace(0.0, 1.0, count)[:, None]
    return world.first_collision(path) >= 0


def valid_configuration(world, q):
    """Collision-free (obstacles and self) with the minimum clearance."""
    return not world.in_collision(q) and world.clearance(q, cutoff=1.0) >= MIN_CLEARANCE


def generate(robot, count, seed, out):
    """Write ``count`` problems and the index; returns the relative scene paths."""
    urdf_rel, joints, held = ROBOTS[robot]
    urdf = os.path.join(ROBOTS_DIR, urdf_rel)
    model = RobotModel.from_urdf_file(urdf, [SHARE], planned_joints=joints,
                                      held_positions=held)
    geometry = RobotGeometry(model)
    low = np.maximum(model.lower_limits, -math.pi)
    high = np.minimum(model.upper_limits, math.pi)
    rng = np.random.default_rng(seed)
    kind = f'{robot}_generated'
    os.makedirs(os.path.join(out, kind), exist_ok=True)
    paths = []
    for index in range(1, count + 1):
        problem = None
        for layout in range(LAYOUT_TRIES):
            entries = random_obstacles(rng, int(rng.integers(4, 9)))
            obstacles = [to_obstacle(e) for e in entries]
            if any(base_clearance(geometry, o, np.zeros(model.dof)) < BASE_CLEARANCE
                   for o in obstacles[1:]):
                continue
            world = CollisionWorld(geometry, obstacles)
            free = []
            for _ in range(PAIR_TRIES):
                q = rng.uniform(low, high)
                if not valid_configuration(world, q):
                    continue
                partner = next((p for p in free if np.linalg.norm(p - q) >= MIN_SEPARATION
                                and straight_motion_collides(world, p, q)), None)
                if partner is not None:
                    problem = (entries, partner, q, layout)
                    break
                free.append(q)
            if problem:
                break
        if problem is None:
            raise RuntimeError(f'problem {index}: no non-trivial start/goal pair found in '
                               f'{LAYOUT_TRIES} layouts')
        entries, start, goal, layout = problem
        relative = f'{kind}/{index:04d}.yaml'
        write_scene(os.path.join(out, relative), robot, seed, urdf, joints, start, goal,
                    entries, held)
        paths.append(relative)
        print(f'{relative}: {len(entries) - 1} obstacles, |goal - start| = '
              f'{np.linalg.norm(goal - start):.2f} rad, layout {layout + 1}', file=sys.stderr)
    with open(os.path.join(out, 'index.json'), 'w', encoding='utf-8') as stream:
        json.dump({kind: paths}, stream, indent=2)
    return paths


def _flow(values):
    return '[' + ', '.join(repr(float(v)) for v in values) + ']'


def write_scene(path, robot, seed, urdf, joints, start, goal, entries, held=None):
    """Write one scene file (SCENE_FORMAT); ``held``: the joints written to ``fixed``."""
    lines = [f'# Generated by benchmarks/generate_problems.py --robot {robot} --seed {seed}',
             'version: 1', 'robot:', f'  urdf: {urdf}', f'  package_paths: [{SHARE}]',
             f'joints: [{", ".join(joints)}]', 'start:']
    lines += [f'  {n}: {float(v)!r}' for n, v in zip(joints, start)]
    lines.append('goal:')
    lines += [f'  {n}: {float(v)!r}' for n, v in zip(joints, goal)]
    fixed = ', '.join(f'{n}: {float(v)!r}' for n, v in (held or {}).items())
    lines += [f'fixed: {{{fixed}}}', 'obstacles:']
    for e in entries:
        lines.append(f'- name: {e["name"]}')
        lines.append(f'  type: {e["type"]}')
        if e['type'] == 'box':
            lines.append(f'  size: {_flow(e["size"])}')
        else:
            lines.append(f'  radius: {float(e["radius"])!r}')
            lines.append(f'  length: {float(e["length"])!r}')
        lines.append(f'  position: {_flow(e["position"])}')
        lines.append(f'  orientation: {_flow(e["orientation"])}')
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write('\n'.join(lines) + '\n')


def main(argv=None):
    """Command line entry; returns an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--robot', choices=sorted(ROBOTS), required=True)
    parser.add_argument('--count', type=int, default=10)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--out', required=True, help='output directory')
    args = parser.parse_args(argv)
    generate(args.robot, args.count, args.seed, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
