# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Check converted MotionBenchMaker scenes against the exact Panda collision geometry.

Independent of the planner package: loads the Panda URDF with yourdfpy (exact collision meshes
and the finger boxes), places the robot at each scene's start and goal (fingers at the scene's
``fixed`` value), and measures the distance to every obstacle with python-fcl. Reports per scene
type the smallest start and goal clearance and the number of configurations in collision, and
lists every start or goal outside the URDF joint limits.

Expected, from ``benchmarks/data/mbm/README.md``: no start or goal in collision, the smallest
clearance about 2.7 mm, and exactly four goals above ``panda_joint4``'s upper limit
(``table_pick`` 31 and 49, ``table_under_pick`` 3 and 97).

Usage::

    python benchmarks/check_mbm_scenes.py [--scenes DIR] [--per-type N | --all]

Exit code: 0 when the expectations hold for the scenes checked, 1 otherwise, 2 on input errors.
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import fcl
import numpy as np
import trimesh
import yaml
import yourdfpy

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SCENES = REPO_ROOT / 'benchmarks' / 'out' / 'mbm_scenes'
YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
EXPECTED_OUT_OF_LIMITS = {
    ('table_pick', 31, 'goal', 'panda_joint4'),
    ('table_pick', 49, 'goal', 'panda_joint4'),
    ('table_under_pick', 3, 'goal', 'panda_joint4'),
    ('table_under_pick', 97, 'goal', 'panda_joint4'),
}
README_MIN_CLEARANCE = 0.0027


def quat_to_matrix(quat):
    """Rotation matrix of a unit quaternion.

    Args:
        quat (list[float]): Quaternion (x, y, z, w).

    Returns:
        np.ndarray: 3x3 rotation matrix.
    """
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def collision_trimesh(geometry, handler):
    """Triangle mesh of one URDF collision geometry, in the collision element's frame.

    Args:
        geometry (yourdfpy.Geometry): The geometry.
        handler (callable): Resolves a mesh filename to a local path.

    Returns:
        trimesh.Trimesh or None: The mesh, or ``None`` for an empty geometry.
    """
    if geometry.box is not None:
        return trimesh.creation.box(extents=geometry.box.size)
    if geometry.cylinder is not None:
        return trimesh.creation.cylinder(radius=geometry.cylinder.radius,
                                         height=geometry.cylinder.length, sections=64)
    if geometry.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=4, radius=geometry.sphere.radius)
    if geometry.mesh is not None:
        mesh = trimesh.load(handler(geometry.mesh.filename), force='mesh')
        if geometry.mesh.scale is not None:
            mesh.apply_scale(geometry.mesh.scale)
        return mesh
    return None


class PandaChecker:
    """Exact-geometry distance queries between the Panda and primitive obstacles."""

    def __init__(self, urdf, package_paths):
        """Load the robot and build one FCL BVH per collision geometry.

        Args:
            urdf (str): URDF path.
            package_paths (list[str]): Directories that ``package://`` URIs resolve against.
        """
        roots = [Path(p) for p in package_paths]

        def handler(fname):
            if fname.startswith('package://'):
                rel = fname[len('package://'):]
                for root in roots:
                    candidate = root / rel
                    if candidate.exists():
                        return str(candidate)
                raise FileNotFoundError(f'cannot resolve {fname} in {package_paths}')
            return fname

        self.robot = yourdfpy.URDF.load(
            urdf, load_collision_meshes=True, build_collision_scene_graph=True,
            filename_handler=handler)
        # One entry per <collision> element. yourdfpy's collision_scene keeps only one of
        # several unnamed primitives per link (the Panda fingers have four boxes each), so the
        # geometry is built here from the URDF elements; link poses come from the scene graph.
        self.nodes = []
        for link in self.robot.robot.links:
            for k, col in enumerate(link.collisions):
                mesh = collision_trimesh(col.geometry, handler)
                if mesh is None:
                    continue
                origin = np.eye(4) if col.origin is None else np.asarray(col.origin)
                model = fcl.BVHModel()
                model.beginModel(len(mesh.vertices), len(mesh.faces))
                model.addSubModel(np.asarray(mesh.vertices, dtype=float),
                                  np.asarray(mesh.faces, dtype=np.int32))
                model.endModel()
                label = f'{link.name}[{k}]'
                obj = fcl.CollisionObject(model, fcl.Transform())
                self.nodes.append((label, link.name, origin, obj))
        if not self.nodes:
            raise ValueError(f'{urdf}: no collision geometry loaded')
        self.limits = {}
        for name, joint in self.robot.joint_map.items():
            if joint.limit is not None and joint.type in ('revolute', 'prismatic'):
                self.limits[name] = (joint.limit.lower, joint.limit.upper)

    def set_configuration(self, cfg):
        """Move the robot's collision objects to a configuration.

        Args:
            cfg (dict): Joint name -> position (non-listed actuated joints stay at 0).
        """
        full = {name: 0.0 for name in self.robot.actuated_joint_names}
        full.update({k: v for k, v in cfg.items() if k in full})
        self.robot.update_cfg(full)
        link_tf = {}
        for _, link, origin, obj in self.nodes:
            if link not in link_tf:
                link_tf[link] = self.robot.get_transform(link, collision_geometry=True)
            tf = link_tf[link] @ origin
            obj.setTransform(fcl.Transform(tf[:3, :3], tf[:3, 3]))

    def min_distance(self, obstacles):
        """Smallest robot-obstacle distance in the current configuration.

        Args:
            obstacles (list[tuple[str, fcl.CollisionObject]]): Named obstacles.

        Returns:
            tuple[float, str, str, bool]: Distance (0 when colliding), robot geometry node,
            obstacle name, and whether any pair is in collision.
        """
        best = (math.inf, '', '', False)
        creq = fcl.CollisionRequest()
        dreq = fcl.DistanceRequest()
        for node, _, _, robj in self.nodes:
            for name, oobj in obstacles:
                cres = fcl.CollisionResult()
                if fcl.collide(robj, oobj, creq, cres):
                    return (0.0, node, name, True)
                dres = fcl.DistanceResult()
                dist = fcl.distance(robj, oobj, dreq, dres)
                if dist < best[0]:
                    best = (dist, node, name, False)
        return best


def build_obstacles(doc, where):
    """Create FCL objects for a scene's obstacles.

    Args:
        doc (dict): The scene document.
        where (str): Scene path for error messages.

    Returns:
        list[tuple[str, fcl.CollisionObject]]: Named obstacles.

    Raises:
        ValueError: For obstacle types this checker does not handle.
    """
    out = []
    for obs in doc.get('obstacles') or []:
        kind = obs['type']
        if kind == 'box':
            geom = fcl.Box(*[float(v) for v in obs['size']])
        elif kind == 'cylinder':
            geom = fcl.Cylinder(float(obs['radius']), float(obs['length']))
        elif kind == 'sphere':
            geom = fcl.Sphere(float(obs['radius']))
        else:
            raise ValueError(f'{where}: obstacle {obs.get("name")!r}: type {kind!r} unsupported')
        rot = quat_to_matrix(obs.get('orientation', [0.0, 0.0, 0.0, 1.0]))
        pos = np.asarray(obs['position'], dtype=float)
        out.append((obs['name'], fcl.CollisionObject(geom, fcl.Transform(rot, pos))))
    return out


def load_index(scenes_dir):
    """Read the converter's index.

    Args:
        scenes_dir (Path): Directory holding ``index.json``.

    Returns:
        dict: Scene type -> list of scene paths relative to ``scenes_dir``.
    """
    return json.loads((scenes_dir / 'index.json').read_text(encoding='utf-8'))


def check(scenes_dir, per_type):
    """Check the scenes and print the report.

    Args:
        scenes_dir (Path): Directory written by ``mbm_to_scenes.py``.
        per_type (int): Scenes per type to check (<= 0: all).

    Returns:
        int: 0 when the expectations hold, 1 otherwise.
    """
    index = load_index(scenes_dir)
    checker = None
    rows = []
    out_of_limits = set()
    collisions = []
    checked = set()
    t0 = time.perf_counter()
    for kind in sorted(index):
        files = index[kind][:per_type] if per_type > 0 else index[kind]
        stats = {'start': (math.inf, ''), 'goal': (math.inf, '')}
        n_coll = 0
        for rel in files:
            path = scenes_dir / rel
            doc = yaml.load(path.read_text(encoding='utf-8'), Loader=YAML_LOADER)
            idx = int(Path(rel).stem)
            checked.add((kind, idx))
            if checker is None:
                robot = doc['robot']
                checker = PandaChecker(robot['urdf'], robot.get('package_paths') or [])
                t_load = time.perf_counter() - t0
            obstacles = build_obstacles(doc, rel)
            fixed = doc.get('fixed') or {}
            for role in ('start', 'goal'):
                q = doc[role]
                for joint in doc['joints']:
                    lo, hi = checker.limits[joint]
                    if not lo <= q[joint] <= hi:
                        out_of_limits.add((kind, idx, role, joint))
                        print(f'  out of limits: {kind} {idx:04d} {role} {joint} = '
                              f'{q[joint]:.6f} not in [{lo}, {hi}] '
                              f'(by {max(lo - q[joint], q[joint] - hi):.2e})')
                cfg = dict(q)
                cfg.update(fixed)
                checker.set_configuration(cfg)
                dist, node, name, hit = checker.min_distance(obstacles)
                if hit:
                    n_coll += 1
                    collisions.append((kind, idx, role, node, name))
                    print(f'  COLLISION: {kind} {idx:04d} {role}: {node} with {name}')
                if dist < stats[role][0]:
                    stats[role] = (dist, f'{idx:04d} {node}/{name}')
        rows.append((kind, len(files), stats, n_coll))
    elapsed = time.perf_counter() - t0
    print(f'{"scene type":<18} {"n":>4} {"min start [mm]":>15} {"min goal [mm]":>14} '
          f'{"colliding":>9}  closest (start | goal)')
    overall = math.inf
    for kind, n, stats, n_coll in rows:
        s, g = stats['start'], stats['goal']
        overall = min(overall, s[0], g[0])
        print(f'{kind:<18} {n:>4} {s[0] * 1e3:>15.2f} {g[0] * 1e3:>14.2f} {n_coll:>9}  '
              f'{s[1]} | {g[1]}')
    n_scenes = sum(r[1] for r in rows)
    print(f'overall min start/goal clearance: {overall * 1e3:.2f} mm '
          f'(README: {README_MIN_CLEARANCE * 1e3:.1f} mm); '
          f'{len(collisions)} of {2 * n_scenes} configurations in collision')
    expected = {e for e in EXPECTED_OUT_OF_LIMITS if (e[0], e[1]) in checked}
    print(f'out-of-limit start/goal values: {len(out_of_limits)} '
          f'(expected {len(expected)} among the scenes checked)')
    print(f'checked {n_scenes} scenes in {elapsed:.1f} s '
          f'(robot load {t_load:.1f} s)' if checker else 'no scenes checked')
    ok = not collisions and out_of_limits == expected
    if out_of_limits != expected:
        print(f'unexpected out-of-limit set: extra {sorted(out_of_limits - expected)}, '
              f'missing {sorted(expected - out_of_limits)}')
    print('OK' if ok else 'MISMATCH with the benchmark README')
    return 0 if ok else 1


def main(argv=None):
    """Run the check.

    Args:
        argv (list[str] or None): Arguments without the program name.

    Returns:
        int: 0 when the expectations hold, 1 otherwise, 2 on input errors.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--scenes', default=str(DEFAULT_SCENES),
                        help='directory written by mbm_to_scenes.py (default: %(default)s)')
    group = parser.add_mutually_exclusive_group()
    group.add_argument('--per-type', type=int, default=15,
                       help='scenes per type to check (default: %(default)s)')
    group.add_argument('--all', action='store_true', help='check every scene in the index')
    args = parser.parse_args(argv)
    scenes_dir = Path(args.scenes)
    if not (scenes_dir / 'index.json').is_file():
        print(f'error: {scenes_dir / "index.json"} not found; run benchmarks/mbm_to_scenes.py',
              file=sys.stderr)
        return 2
    try:
        return check(scenes_dir, 0 if args.all else args.per_type)
    except (OSError, ValueError, KeyError, yaml.YAMLError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
