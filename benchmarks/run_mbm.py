# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""MotionBenchMaker: the potential-field planner against OMPL's RRTConnect, side by side.

Both planners get the same problems, the same collision geometry (this package's
CollisionWorld on the exact meshes) and the same time budget. Every path either reports is
then verified by an independent checker (yourdfpy forward kinematics and FCL on the exact
meshes, benchmarks/check_mbm_scenes.py) at a dense joint-space interpolation, and against the
URDF limits.

    python benchmarks/run_mbm.py --per-type 15 --budget 2.0
    # problems for another robot (benchmarks/generate_problems.py), its parameters:
    python benchmarks/run_mbm.py --scenes benchmarks/out/generated_ur5
        --params config/ur5.yaml --per-type 10 --budget 2.0

Prints a progress line per problem on stderr and a table per scene type on stdout.
"""

import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time

import fcl
import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
sys.path.insert(0, HERE)

from check_mbm_scenes import build_obstacles, PandaChecker  # noqa: E402
from workspace_pf_planner import cli  # noqa: E402
from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.planning.warmup import load_compiled_kernels  # noqa: E402
from workspace_pf_planner.model.robot_model import RobotModel  # noqa: E402
from workspace_pf_planner.scene import load_scene, resolve_problem  # noqa: E402

# Slack of the joint-limit check [rad]: a timed point at a waypoint the path puts exactly at
# a limit comes out of the timing's arithmetic up to an ulp past it (1.7628000000000001).
LIMIT_ROUNDING = 1e-12


class IndependentVerifier:
    """Checks reported paths with yourdfpy + FCL, sharing no code with the planner."""

    def __init__(self, urdf, package_paths, step):
        """Load the robot; ``step`` is the largest joint change between checks [rad]."""
        self.checker = PandaChecker(urdf, list(package_paths))  # any URDF, despite the name
        self.step = step
        self.robot_name = os.path.splitext(os.path.basename(urdf))[0]
        # Mimic joint -> (master, multiplier, offset), resolved through mimic chains.
        direct = {name: (joint.mimic.joint,
                         1.0 if joint.mimic.multiplier is None else float(joint.mimic.multiplier),
                         0.0 if joint.mimic.offset is None else float(joint.mimic.offset))
                  for name, joint in self.checker.robot.joint_map.items()
                  if joint.mimic is not None}
        self.mimic = {}
        for name, (master, multiplier, offset) in direct.items():
            seen = {name}
            while master in direct and master not in seen:
                seen.add(master)
                up, m2, o2 = direct[master]
                master, multiplier, offset = up, multiplier * m2, multiplier * o2 + offset
            self.mimic[name] = (master, multiplier, offset)
        # The URDF's joints parent before child, for forward kinematics from the parsed
        # model: yourdfpy's scene graph update costs more than the collision checks.
        urdf = self.checker.robot.robot
        children = {}
        for joint in urdf.joints:
            children.setdefault(joint.parent, []).append(joint)
        root = ({link.name for link in urdf.links} -
                {joint.child for joint in urdf.joints}).pop()
        self.chain, frontier = [], [root]
        while frontier:
            for joint in children.get(frontier.pop(), []):
                self.chain.append(joint)
                frontier.append(joint.child)
        self.root = root
        self.robot_objects = [node[3] for node in self.checker.nodes]

    def pose_robot(self, cfg):
        """Move the robot's collision objects to ``cfg`` (joint name -> position).

        Joints not in ``cfg`` stay at 0; mimic joints follow their masters. The same
        transforms as yourdfpy's ``update_cfg`` and ``get_transform``, from the parsed URDF.
        """
        links = {self.root: np.eye(4)}
        for joint in self.chain:
            T = links[joint.parent] @ (np.eye(4) if joint.origin is None else joint.origin)
            if joint.type in ('revolute', 'continuous', 'prismatic'):
                value = float(cfg.get(joint.name, 0.0))
                if joint.name in self.mimic:
                    master, multiplier, offset = self.mimic[joint.name]
                    value = multiplier * float(cfg.get(master, 0.0)) + offset
                axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0),
                                  float)
                motion = np.eye(4)
                if joint.type == 'prismatic':
                    motion[:3, 3] = axis * value
                else:
                    motion[:3, :3] = _axis_rotation(axis / np.linalg.norm(axis), value)
                T = T @ motion
            links[joint.child] = T
        for _, link, origin, obj in self.checker.nodes:
            tf = links[link] @ origin
            obj.setTransform(fcl.Transform(tf[:3, :3], tf[:3, 3]))
        return links

    def verify(self, scene_doc, joint_names, waypoints):
        """(ok, reason) for a path of joint vectors, interpolated densely."""
        obstacles = build_obstacles(scene_doc, 'scene')
        fixed = dict(scene_doc.get('fixed') or {})
        limits = self.checker.limits
        request = fcl.CollisionRequest()
        waypoints = np.asarray(waypoints, float)
        if not len(waypoints):
            return False, 'empty path'
        robot, world = fcl.DynamicAABBTreeCollisionManager(), \
            fcl.DynamicAABBTreeCollisionManager()
        robot.registerObjects(self.robot_objects)
        world.registerObjects([obstacle for _, obstacle in obstacles])
        robot.setup()
        world.setup()
        start = np.array([scene_doc['start'][n] for n in joint_names])
        goal = np.array([scene_doc['goal'][n] for n in joint_names])
        if np.abs(waypoints[0] - start).max() > 1e-6:
            return False, 'path does not begin at the start'
        if np.abs(waypoints[-1] - goal).max() > 0.011:
            return False, 'path does not end at the goal'
        for i in range(len(waypoints) - 1):
            a, b = waypoints[i], waypoints[i + 1]
            count = max(1, int(math.ceil(np.abs(b - a).max() / self.step)))
            for k in range(0 if i == 0 else 1, count + 1):
                q = a + (b - a) * (k / count)
                for name, value in zip(joint_names, q):
                    low, high = limits[name]
                    if not low - LIMIT_ROUNDING <= value <= high + LIMIT_ROUNDING:
                        return False, f'{name}={value:.4f} outside [{low}, {high}]'
                cfg = dict(fixed)
                cfg.update(zip(joint_names, q))
                self.pose_robot(cfg)
                robot.update()
                data = fcl.CollisionData(request=request)
                robot.collide(world, data, fcl.defaultCollisionCallback)
                if not data.result.is_collision:
                    continue
                # The broad phase says some pair touches: name the first, in order.
                for label, _, _, robot_object in self.checker.nodes:
                    for name, obstacle in obstacles:
                        if fcl.collide(robot_object, obstacle, request, fcl.CollisionResult()):
                            return False, f'{label} hits {name} at segment {i}'
        return True, ''


def _axis_rotation(axis, angle):
    """Return the rotation (3, 3) by ``angle`` about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K


def run_pf(scene_path, params_path, workdir):
    """Run the offline command (in-process) on one scene; its result document."""
    output = os.path.join(workdir, 'result.json')
    if os.path.exists(output):
        os.remove(output)
    with open(os.devnull, 'w') as devnull:
        stdout, stderr = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = devnull
        try:
            code = cli.run([scene_path, '--params', params_path, '--output', output, '--quiet'])
        finally:
            sys.stdout, sys.stderr = stdout, stderr
    with open(output, 'r', encoding='utf-8') as stream:
        result = json.load(stream)
    result['exit_code'] = code
    return result


class OmplRunner:
    """RRTConnect + simplification on this package's collision geometry."""

    def __init__(self, budget, max_step):
        """``max_step``: longest joint-space motion left unchecked [rad]."""
        from ompl import util as ou
        ou.setLogLevel(ou.LOG_WARN if hasattr(ou, 'LOG_WARN') else ou.LogLevel.LOG_WARN)
        self.budget = budget
        self.max_step = max_step
        self._robots = {}

    def world(self, scene):
        """Return the scene's resolved problem and its CollisionWorld on the exact meshes.

        The robot's geometry is built once per robot and held positions, outside any clock,
        as the planner's own start-up is.
        """
        model = RobotModel.from_urdf_file(scene.urdf_path, scene.package_paths)
        problem = resolve_problem(scene, model)
        key = (scene.urdf_path, tuple(sorted(problem.model.held_positions.items())))
        if key not in self._robots:
            self._robots[key] = RobotGeometry(problem.model)
        return problem, CollisionWorld(self._robots[key], problem.obstacles)

    def run(self, scene, budget=None):
        """Plan one scene in ``budget`` seconds (None: the runner's); a result document.

        The budget bounds the solve and the simplification together: past it, the validity
        checker refuses every state, so that what is left of a simplification pass (OMPL
        checks its time only between the pass's steps) rejects every change at once.
        """
        from ompl import base as ob, geometric as og
        budget = self.budget if budget is None else budget
        problem, world = self.world(scene)
        model = problem.model
        names = list(model.joint_names)
        if not (model.within_limits(problem.start) and model.within_limits(problem.goal)):
            return {'status': 'goal_out_of_limits', 'joint_names': names, 'path': [],
                    'planning_time': 0.0}
        n = model.dof
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        for k in range(n):
            bounds.setLow(k, float(model.lower_limits[k]))
            bounds.setHigh(k, float(model.upper_limits[k]))
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        deadline = math.inf

        def valid(state):
            return time.perf_counter() < deadline and not world.in_collision(
                np.array([state[i] for i in range(n)]))

        setup.setStateValidityChecker(valid)
        info = setup.getSpaceInformation()
        info.setStateValidityCheckingResolution(self.max_step / space.getMaximumExtent())
        start, goal = space.allocState(), space.allocState()
        for k in range(n):
            start[k] = float(problem.start[k])
            goal[k] = float(problem.goal[k])
        setup.setStartAndGoalStates(start, goal)
        setup.setPlanner(og.RRTConnect(info))
        began = time.perf_counter()
        deadline = began + budget
        solved = setup.solve(budget)
        exact = bool(solved) and setup.haveExactSolutionPath()
        path = []
        if exact:
            geometric = setup.getSolutionPath()
            remaining = deadline - time.perf_counter()
            if remaining > 0.0:
                # Not SimpleSetup.simplifySolution: with no time left it simplifies to the
                # end, and with some it runs one whole pass first (atLeastOnce).
                setup.getPathSimplifier().simplify(geometric, remaining, False)
            path = [[geometric.getState(i)[k] for k in range(n)]
                    for i in range(geometric.getStateCount())]
        elapsed = time.perf_counter() - began
        return {'status': 'reached' if exact else 'timeout', 'joint_names': names,
                'path': path, 'planning_time': elapsed}


def path_length(path):
    """Joint-space length of a path [rad]."""
    path = np.asarray(path, float)
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0


def percentile(values, fraction):
    """Nearest-rank percentile of a non-empty list."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(math.ceil(fraction * len(ordered))) - 1)]


def add_arguments(parser, per_type=15):
    """Add the arguments every MotionBenchMaker script takes to ``parser``."""
    parser.add_argument('--scenes', default=os.path.join(HERE, 'out', 'mbm_scenes'))
    parser.add_argument('--per-type', type=int, default=per_type)
    parser.add_argument('--types', default='')
    parser.add_argument('--budget', type=float, default=2.0, help='seconds per problem')
    parser.add_argument('--params', default=os.path.join(REPO, 'config', 'panda.yaml'))
    parser.add_argument('--verify-step', type=float, default=0.005,
                        help='joint-space step of the independent check [rad]')
    parser.add_argument('--json', help='write every result here')


class Benchmark:
    """The setup and loop the MotionBenchMaker scripts share.

    The scene index (made by mbm_to_scenes.py when the default folder has none), the
    planner's parameters with the budget as its time limit, the problems in order with a
    progress count, and the independent check of each reported path.
    """

    def __init__(self, args, prefix, only=''):
        """Read the index and write the parameters (``args`` from ``add_arguments``).

        ``only``: comma-separated scene files (as in the index) to run alone.
        """
        # As the node and the scripts do: no problem's time includes compiling the kernels
        # (after a change of kernels.py the first plan would otherwise pay ~20 s).
        load_compiled_kernels()
        self.args = args
        self.index_path = os.path.join(args.scenes, 'index.json')
        if not os.path.exists(self.index_path):
            import mbm_to_scenes
            mbm_to_scenes.main(['--out', args.scenes])
        with open(self.index_path, 'r', encoding='utf-8') as stream:
            index = json.load(stream)
        self.types = [t for t in index if not args.types or t in args.types.split(',')]
        only = set(filter(None, only.split(',')))
        self.problems = [(t, relative) for t in self.types for relative in
                         index[t][:args.per_type] if not only or relative in only]
        with open(args.params, 'r', encoding='utf-8') as stream:
            params_doc = yaml.safe_load(stream)
        params_doc['/**']['ros__parameters']['time_limit'] = args.budget
        self.workdir = tempfile.mkdtemp(prefix=prefix)
        self.params_path = os.path.join(self.workdir, 'params.yaml')
        with open(self.params_path, 'w', encoding='utf-8') as stream:
            yaml.safe_dump(params_doc, stream)
        self.verifier = None
        self.done = 0

    def __iter__(self):
        """Yield (scene type, scene file as in the index, its path, its document, Scene)."""
        for scene_type, relative in self.problems:
            scene_path = os.path.join(self.args.scenes, relative)
            with open(scene_path, 'r', encoding='utf-8') as stream:
                doc = yaml.safe_load(stream)
            scene = load_scene(scene_path)
            if self.verifier is None:
                self.verifier = IndependentVerifier(scene.urdf_path, scene.package_paths,
                                                    self.args.verify_step)
            self.done += 1
            yield scene_type, relative, scene_path, doc, scene

    def run_pf(self, scene_path):
        """Run the offline command on one scene file; its result document."""
        return run_pf(scene_path, self.params_path, self.workdir)

    def check(self, doc, result):
        """Return (waypoints, reached, verified, reason) of a result document.

        The path is checked from ``doc``'s start to its goal: a caller whose goal is not a
        configuration puts the path's end there.
        """
        waypoints = reported_waypoints(doc, result)
        reached = result['status'] == 'reached'
        verified, reason = (self.verifier.verify(doc, result['joint_names'], waypoints)
                            if reached else (False, ''))
        return waypoints, reached, verified, reason

    def progress(self, relative, planner, result, reached, verified, reason):
        """Print the problem's progress line on stderr."""
        print(f'[{self.done}/{len(self.problems)}] {relative} {planner}: {result["status"]} '
              f'{result["planning_time"] * 1e3:.0f} ms'
              + (f' verify FAILED: {reason}' if reached and not verified else ''),
              file=sys.stderr, flush=True)

    def groups(self, rows, planners):
        """Yield (scene type, planner, its rows) per type then for 'all', where there are rows."""
        for scene_type in self.types + ['all']:
            for planner in planners:
                mine = [r for r in rows if r['planner'] == planner and (
                    scene_type == 'all' or r['type'] == scene_type)]
                if mine:
                    yield scene_type, planner, mine

    def write_json(self, rows):
        """Write the rows to ``--json``, when given."""
        if self.args.json:
            with open(self.args.json, 'w', encoding='utf-8') as stream:
                json.dump(rows, stream, indent=1, default=lambda v: None)


def reported_waypoints(doc, result):
    """Return a result document's path (its timed points when it has them) from the start."""
    waypoints = np.asarray(result['trajectory']['positions'] if result.get('trajectory')
                           else result['path'], float)
    start = np.array([doc['start'][n] for n in result['joint_names']])
    if len(waypoints) and np.abs(waypoints[0] - start).max() > 1e-9:
        # The timed points begin after the start, where the arm rests first.
        waypoints = np.vstack([start, waypoints])
    return waypoints


def main(argv=None):
    """Run the comparison; returns an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    add_arguments(parser)
    parser.add_argument('--planners', default='pf,ompl')
    args = parser.parse_args(argv)
    bench = Benchmark(args, 'mbm_')
    planners = args.planners.split(',')
    ompl = OmplRunner(args.budget, 0.02) if 'ompl' in planners else None
    rows = []
    for scene_type, relative, scene_path, doc, scene in bench:
        for planner in planners:
            result = bench.run_pf(scene_path) if planner == 'pf' else ompl.run(scene)
            _, reached, verified, reason = bench.check(doc, result)
            infeasible_ok = result['status'] == 'goal_out_of_limits'
            rows.append({'type': scene_type, 'scene': relative, 'planner': planner,
                         'status': result['status'], 'time': result['planning_time'],
                         'length': path_length(result['path']) if reached else None,
                         'verified': verified, 'reason': reason,
                         'success': (reached and verified) or infeasible_ok})
            bench.progress(relative, planner, result, reached, verified, reason)
    robot = bench.verifier.robot_name if bench.verifier else '?'
    source = ('MotionBenchMaker' if os.path.abspath(args.scenes) == os.path.join(
        HERE, 'out', 'mbm_scenes') else f'{bench.index_path}')
    print(f'{source}, robot {robot}, {args.per_type} problems per type, budget {args.budget} s,'
          f' verify step {args.verify_step} rad')
    print('| scene type | planner | success | median time [ms] | p95 time [ms] | '
          'median path length [rad] | reported but failed verification |')
    print('|---|---|---|---|---|---|---|')
    for scene_type, planner, mine in bench.groups(rows, planners):
        times = [r['time'] * 1e3 for r in mine]
        lengths = [r['length'] for r in mine if r['success'] and r['length'] is not None]
        bad = sum(1 for r in mine if r['status'] == 'reached' and not r['verified'])
        print(f'| {scene_type} | {planner} | {sum(r["success"] for r in mine)}/{len(mine)} '
              f'| {statistics.median(times):.0f} | {percentile(times, 0.95):.0f} | '
              f'{statistics.median(lengths) if lengths else float("nan"):.2f} | {bad} |')
    bench.write_json(rows)
    return 0


if __name__ == '__main__':
    sys.exit(main())
