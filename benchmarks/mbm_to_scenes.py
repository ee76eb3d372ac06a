# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Convert the MotionBenchMaker Panda problems into the project's scene files.

Reads ``problems/<type>_panda/sceneNNNN.yaml`` (a MoveIt ``PlanningScene``) and
``requestNNNN.yaml`` (a MoveIt ``MotionPlanRequest``) straight from the archive and writes
``<out>/<type>/NNNN.yaml`` in the format of ``docs/SCENE_FORMAT.md``, plus ``<out>/index.json``
mapping each scene type to its scene files (paths relative to ``<out>``).

The robot is example-robot-data's ``panda.urdf`` from the running interpreter's site-packages.
The fingers are written to ``fixed`` with the problem's value (0.065, beyond the URDF's 0.04
limit, on purpose); ``panda_finger_joint2`` mimics ``panda_finger_joint1`` and is not listed.

Usage::

    python benchmarks/mbm_to_scenes.py [--archive PATH] [--out DIR] [--per-type N]
                                       [--types t1,t2]

The archive is ``--archive``, else ``$MBM_ARCHIVE``, else the copy in the repository,
``benchmarks/data/mbm/panda_problems.tar.bz2`` (its README credits the authors).
"""

import argparse
import json
import math
import os
import re
import sys
import sysconfig
import tarfile
from pathlib import Path

import yaml

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_ARCHIVE = REPO_ROOT / 'benchmarks' / 'data' / 'mbm' / 'panda_problems.tar.bz2'
DEFAULT_OUT = REPO_ROOT / 'benchmarks' / 'out' / 'mbm_scenes'
ARCHIVE_ENV = 'MBM_ARCHIVE'
URDF_REL = Path('example-robot-data', 'robots', 'panda_description', 'urdf', 'panda.urdf')
ARM_JOINTS = [f'panda_joint{i}' for i in range(1, 8)]
FINGER_JOINT = 'panda_finger_joint1'
FINGER_MIMIC = 'panda_finger_joint2'
# Frames that coincide with the URDF root (panda_link0) in these problems.
ROOT_FRAMES = ('', 'world', '/world', 'panda_link0', '/panda_link0')
YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
MEMBER_RE = re.compile(r'(?:^|/)problems/([^/]+)_panda/(scene|request)(\d{4})\.yaml$')


class ConversionError(Exception):
    """A problem file that this converter cannot translate faithfully."""


def find_panda_urdf():
    """Locate example-robot-data's Panda URDF and its package:// share directory.

    Returns:
        tuple[Path, Path]: The absolute URDF path and the ``cmeel.prefix/share`` directory.

    Raises:
        ConversionError: If example-robot-data is not installed in this interpreter.
    """
    candidates = []
    try:
        import importlib.util
        spec = importlib.util.find_spec('example_robot_data')
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.origin:
        # .../site-packages/cmeel.prefix/lib/python3.X/site-packages/example_robot_data/...
        for parent in Path(spec.origin).resolve().parents:
            if parent.name == 'cmeel.prefix':
                candidates.append(parent / 'share')
                break
    for key in ('purelib', 'platlib'):
        candidates.append(Path(sysconfig.get_paths()[key]) / 'cmeel.prefix' / 'share')
    for share in candidates:
        urdf = share / URDF_REL
        if urdf.is_file():
            return urdf.resolve(), share.resolve()
    raise ConversionError(
        'example-robot-data panda.urdf not found under '
        + ', '.join(str(c) for c in candidates)
        + '; install the example-robot-data package in this interpreter')


def resolve_archive(arg):
    """Choose the archive path from the CLI argument, the environment or the default.

    Args:
        arg (str or None): The ``--archive`` value.

    Returns:
        Path: The archive to read.
    """
    if arg:
        return Path(arg)
    env = os.environ.get(ARCHIVE_ENV)
    if env:
        return Path(env)
    return DEFAULT_ARCHIVE


def _vec(value, keys, what):
    """Read a vector given either as a list or as a mapping with the given keys.

    Args:
        value (list or dict): ``[x, y, z]`` or ``{x: .., y: .., z: ..}``.
        keys (str): Key letters in order, e.g. ``'xyz'`` or ``'xyzw'``.
        what (str): Description used in error messages.

    Returns:
        list[float]: The components.

    Raises:
        ConversionError: If the value has the wrong shape or non-finite components.
    """
    if isinstance(value, dict):
        try:
            out = [float(value[k]) for k in keys]
        except KeyError as exc:
            raise ConversionError(f'{what}: missing key {exc}') from exc
    else:
        out = [float(v) for v in value]
    if len(out) != len(keys) or not all(math.isfinite(v) for v in out):
        raise ConversionError(f'{what}: expected {len(keys)} finite numbers, got {value!r}')
    return out


def _pose(value, what):
    """Read a geometry_msgs/Pose.

    Args:
        value (dict or None): ``{position, orientation}``; ``None`` means identity.
        what (str): Description used in error messages.

    Returns:
        tuple[list[float], list[float]]: Position and unit quaternion (x, y, z, w).

    Raises:
        ConversionError: If the pose is malformed.
    """
    if value is None:
        return [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]
    pos = _vec(value.get('position', [0.0, 0.0, 0.0]), 'xyz', f'{what} position')
    quat = _vec(value.get('orientation', [0.0, 0.0, 0.0, 1.0]), 'xyzw', f'{what} orientation')
    norm = math.sqrt(sum(q * q for q in quat))
    if norm < 1e-9:
        raise ConversionError(f'{what}: zero quaternion')
    if abs(norm - 1.0) > 1e-9:
        quat = [q / norm for q in quat]
    return pos, quat


def _quat_mul(a, b):
    """Hamilton product ``a * b`` of quaternions in (x, y, z, w) order.

    Args:
        a (list[float]): Left quaternion.
        b (list[float]): Right quaternion.

    Returns:
        list[float]: The product.
    """
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]


def _quat_rotate(q, v):
    """Rotate vector ``v`` by unit quaternion ``q`` (x, y, z, w).

    Args:
        q (list[float]): Unit quaternion.
        v (list[float]): Vector.

    Returns:
        list[float]: The rotated vector.
    """
    x, y, z, w = q
    # v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]


def compose(outer, inner):
    """Compose two poses: the result maps inner-frame points through ``outer``.

    Args:
        outer (tuple): ``(position, quaternion)`` of the parent frame.
        inner (tuple): ``(position, quaternion)`` relative to the parent frame.

    Returns:
        tuple[list[float], list[float]]: ``outer * inner``.
    """
    p_o, q_o = outer
    p_i, q_i = inner
    rotated = _quat_rotate(q_o, p_i)
    return [p_o[k] + rotated[k] for k in range(3)], _quat_mul(q_o, q_i)


def _dims(prim, count, what):
    """Check and return a primitive's dimensions.

    Args:
        prim (dict): The SolidPrimitive.
        count (int): Expected number of dimensions.
        what (str): Description used in error messages.

    Returns:
        list[float]: The dimensions, all positive and finite.

    Raises:
        ConversionError: If the dimensions are wrong.
    """
    dims = [float(d) for d in prim.get('dimensions', [])]
    if len(dims) != count or not all(math.isfinite(d) and d > 0.0 for d in dims):
        raise ConversionError(
            f'{what}: expected {count} positive dimensions, got {prim.get("dimensions")!r}')
    return dims


def _primitive_type(prim):
    """Normalize a SolidPrimitive type given by name or by its message constant.

    Args:
        prim (dict): The SolidPrimitive.

    Returns:
        str: ``box``, ``sphere``, ``cylinder``, ``cone`` or the raw value as text.
    """
    kind = prim.get('type')
    by_number = {1: 'box', 2: 'sphere', 3: 'cylinder', 4: 'cone'}
    if isinstance(kind, int):
        return by_number.get(kind, str(kind))
    return str(kind).strip().lower()


def convert_obstacles(scene, where):
    """Translate a PlanningScene's collision objects into scene-format obstacles.

    Args:
        scene (dict): The parsed PlanningScene.
        where (str): Member name used in error messages.

    Returns:
        list[dict]: Obstacles (box, cylinder or sphere) with poses in the robot root frame.

    Raises:
        ConversionError: For meshes, planes, cones, unknown frames or malformed entries.
    """
    world = scene.get('world') or {}
    obstacles = []
    for obj in world.get('collision_objects') or []:
        oid = str(obj.get('id', ''))
        what = f'{where}: object {oid!r}'
        if not oid:
            raise ConversionError(f'{where}: collision object without id')
        operation = obj.get('operation', 0)
        if operation not in (0, b'\x00', '\x00', 'ADD', 'add'):
            raise ConversionError(f'{what}: unsupported operation {operation!r} (only ADD)')
        frame = (obj.get('header') or {}).get('frame_id', '')
        if frame not in ROOT_FRAMES:
            raise ConversionError(f'{what}: unsupported frame_id {frame!r}')
        for key in ('meshes', 'planes', 'subframe_names'):
            if obj.get(key):
                raise ConversionError(
                    f'{what}: has {key}; only box, cylinder and sphere primitives are supported')
        prims = obj.get('primitives') or []
        poses = obj.get('primitive_poses') or []
        if len(prims) != len(poses):
            raise ConversionError(
                f'{what}: {len(prims)} primitives but {len(poses)} primitive_poses')
        if not prims:
            raise ConversionError(f'{what}: no primitives')
        obj_pose = _pose(obj.get('pose'), f'{what} pose')
        for k, (prim, prim_pose) in enumerate(zip(prims, poses)):
            pwhat = f'{what} primitive {k}'
            name = oid if len(prims) == 1 else f'{oid}_{k}'
            position, orientation = compose(obj_pose, _pose(prim_pose, pwhat))
            kind = _primitive_type(prim)
            entry = {'name': name, 'type': kind}
            if kind == 'box':
                entry['size'] = _dims(prim, 3, pwhat)
            elif kind == 'cylinder':
                height, radius = _dims(prim, 2, pwhat)  # SolidPrimitive: [height, radius]
                entry['radius'] = radius
                entry['length'] = height
            elif kind == 'sphere':
                entry['radius'] = _dims(prim, 1, pwhat)[0]
            else:
                raise ConversionError(
                    f'{pwhat}: primitive type {kind!r} is not supported (box, cylinder, sphere)')
            entry['position'] = position
            entry['orientation'] = orientation
            obstacles.append(entry)
    names = [o['name'] for o in obstacles]
    if len(set(names)) != len(names):
        raise ConversionError(f'{where}: duplicate obstacle names {sorted(names)}')
    return obstacles


def convert_request(request, where):
    """Extract start, goal and finger value from a MotionPlanRequest.

    Args:
        request (dict): The parsed MotionPlanRequest.
        where (str): Member name used in error messages.

    Returns:
        tuple[dict, dict, float]: Start and goal of the arm joints, and the finger position.

    Raises:
        ConversionError: If a joint value is missing, inconsistent or non-finite.
    """
    js = (request.get('start_state') or {}).get('joint_state') or {}
    names = list(js.get('name') or [])
    values = [float(v) for v in js.get('position') or []]
    if len(names) != len(values):
        raise ConversionError(f'{where}: start_state has {len(names)} names, {len(values)} values')
    start_all = dict(zip(names, values))
    goals = request.get('goal_constraints') or []
    if len(goals) != 1:
        raise ConversionError(f'{where}: expected exactly 1 goal constraint, got {len(goals)}')
    if goals[0].get('position_constraints') or goals[0].get('orientation_constraints'):
        raise ConversionError(f'{where}: only joint-space goals are supported')
    goal_all = {}
    for jc in goals[0].get('joint_constraints') or []:
        goal_all[str(jc['joint_name'])] = float(jc['position'])
    missing = [j for j in ARM_JOINTS if j not in start_all] + \
        [j for j in ARM_JOINTS if j not in goal_all] + \
        ([FINGER_JOINT] if FINGER_JOINT not in start_all else [])
    if missing:
        raise ConversionError(f'{where}: missing joint values {missing}')
    finger = start_all[FINGER_JOINT]
    if FINGER_MIMIC in start_all and abs(start_all[FINGER_MIMIC] - finger) > 1e-9:
        raise ConversionError(
            f'{where}: {FINGER_MIMIC}={start_all[FINGER_MIMIC]} does not mimic '
            f'{FINGER_JOINT}={finger}')
    start = {j: start_all[j] for j in ARM_JOINTS}
    goal = {j: goal_all[j] for j in ARM_JOINTS}
    for value in list(start.values()) + list(goal.values()) + [finger]:
        if not math.isfinite(value):
            raise ConversionError(f'{where}: non-finite joint value')
    return start, goal, finger


class _FlowDumper(yaml.SafeDumper):
    """YAML dumper writing lists of scalars in flow style and mappings in block style."""


def _represent_list(dumper, data):
    """Represent a list, in flow style when it holds only scalars.

    Args:
        dumper (yaml.Dumper): The dumper.
        data (list): The list.

    Returns:
        yaml.SequenceNode: The node.
    """
    flow = all(not isinstance(v, (list, dict)) for v in data)
    return dumper.represent_sequence('tag:yaml.org,2002:seq', data, flow_style=flow)


_FlowDumper.add_representer(list, _represent_list)


def scene_document(urdf, share, start, goal, finger, obstacles):
    """Build the scene-format mapping.

    Args:
        urdf (Path): Absolute URDF path.
        share (Path): Directory that package:// URIs resolve against.
        start (dict): Arm start configuration.
        goal (dict): Arm goal configuration.
        finger (float): Finger joint position.
        obstacles (list[dict]): Converted obstacles.

    Returns:
        dict: The scene document.
    """
    return {
        'version': 1,
        'robot': {'urdf': str(urdf), 'package_paths': [str(share)]},
        'joints': list(ARM_JOINTS),
        'start': start,
        'goal': goal,
        'fixed': {FINGER_JOINT: finger},
        'obstacles': obstacles,
    }


def dump_scene(doc, source):
    """Serialize a scene document to YAML text.

    Args:
        doc (dict): The scene document.
        source (str): Archive member the scene came from, written as a comment.

    Returns:
        str: YAML text.
    """
    header = f'# Converted from MotionBenchMaker {source} by benchmarks/mbm_to_scenes.py\n'
    body = yaml.dump(doc, Dumper=_FlowDumper, sort_keys=False, default_flow_style=False,
                     width=1000)
    return header + body


def read_archive(archive):
    """Read every scene/request pair from the archive.

    Args:
        archive (Path): The ``.tar.bz2`` file.

    Returns:
        dict: ``{type: {index: {'scene': (name, text), 'request': (name, text)}}}``.

    Raises:
        ConversionError: If the archive has no problems in the expected layout.
    """
    problems = {}
    with tarfile.open(archive, 'r:*') as tar:
        for member in tar:
            if not member.isfile():
                continue
            match = MEMBER_RE.search(member.name)
            if not match:
                continue
            kind, role, index = match.group(1), match.group(2), int(match.group(3))
            handle = tar.extractfile(member)
            text = handle.read().decode('utf-8')
            problems.setdefault(kind, {}).setdefault(index, {})[role] = (member.name, text)
    if not problems:
        raise ConversionError(f'{archive}: no problems/<type>_panda/sceneNNNN.yaml members')
    return problems


def convert(archive, out, per_type, types=None):
    """Convert the archive's problems into scene files and an index.

    Args:
        archive (Path): The ``.tar.bz2`` file.
        out (Path): Output directory.
        per_type (int): Problems per scene type, lowest indices first (<= 0: all).
        types (list[str] or None): Scene types to convert; ``None`` for all.

    Returns:
        dict: ``{type: [relative scene paths]}`` as written to ``index.json``.

    Raises:
        ConversionError: If a problem cannot be converted.
    """
    urdf, share = find_panda_urdf()
    problems = read_archive(archive)
    if types:
        unknown = sorted(set(types) - set(problems))
        if unknown:
            raise ConversionError(
                f'unknown scene types {unknown}; available: {sorted(problems)}')
        selected = list(types)
    else:
        selected = sorted(problems)
    index = {}
    for kind in selected:
        indices = sorted(problems[kind])
        if per_type > 0:
            indices = indices[:per_type]
        (out / kind).mkdir(parents=True, exist_ok=True)
        files = []
        for idx in indices:
            pair = problems[kind][idx]
            if 'scene' not in pair or 'request' not in pair:
                raise ConversionError(
                    f'{kind} problem {idx:04d}: scene or request file missing from archive')
            scene_name, scene_text = pair['scene']
            request_name, request_text = pair['request']
            scene = yaml.load(scene_text, Loader=YAML_LOADER)
            request = yaml.load(request_text, Loader=YAML_LOADER)
            obstacles = convert_obstacles(scene, scene_name)
            start, goal, finger = convert_request(request, request_name)
            doc = scene_document(urdf, share, start, goal, finger, obstacles)
            rel = f'{kind}/{idx:04d}.yaml'
            (out / rel).write_text(dump_scene(doc, scene_name), encoding='utf-8')
            files.append(rel)
        index[kind] = files
    (out / 'index.json').write_text(json.dumps(index, indent=2) + '\n', encoding='utf-8')
    return index


def parse_args(argv):
    """Parse the command line.

    Args:
        argv (list[str] or None): Arguments without the program name.

    Returns:
        argparse.Namespace: The options.
    """
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument(
        '--archive', default=None,
        help=f'MotionBenchMaker archive (default: ${ARCHIVE_ENV}, else {DEFAULT_ARCHIVE})')
    parser.add_argument('--out', default=str(DEFAULT_OUT),
                        help='output directory (default: %(default)s)')
    parser.add_argument('--per-type', type=int, default=100,
                        help='problems per scene type, lowest indices first; 0 = all '
                             '(default: %(default)s)')
    parser.add_argument('--types', default='',
                        help='comma-separated scene types, e.g. box,cage (default: all)')
    return parser.parse_args(argv)


def main(argv=None):
    """Run the converter.

    Args:
        argv (list[str] or None): Arguments without the program name.

    Returns:
        int: 0 on success, 2 on an input error.
    """
    args = parse_args(argv)
    archive = resolve_archive(args.archive)
    if not archive.is_file():
        print(f'error: archive not found: {archive} (pass --archive or set ${ARCHIVE_ENV})',
              file=sys.stderr)
        return 2
    types = [t.strip() for t in args.types.split(',') if t.strip()] or None
    out = Path(args.out)
    try:
        index = convert(archive, out, args.per_type, types)
    except (ConversionError, OSError, tarfile.TarError, yaml.YAMLError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    total = sum(len(v) for v in index.values())
    for kind, files in index.items():
        print(f'{kind}: {len(files)} scenes')
    print(f'wrote {total} scenes and {out / "index.json"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
