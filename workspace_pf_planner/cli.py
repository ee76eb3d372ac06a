# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The offline planning command: ``workspace-pf-plan SCENE.yaml [options]``.

Reads a scene file, plans, prints a one-line summary and writes the plan result JSON, both as
docs/SCENE_FORMAT.md defines them. Exit codes: 0 reached, 1 planned but not reached, 2 input error.
"""

import argparse
import json
import sys
from typing import List, Optional

from .exceptions import InputError, PlannerError
from .collision.robot_geometry import RobotGeometry
from .collision.world import CollisionWorld
from .model.srdf import parse_srdf_disabled_pairs
from .params import PlannerParameters
from .planning.planner import Planner
from .model.robot_model import RobotModel
from .scene import input_error_result, load_scene, resolve_problem, result_to_dict

EXIT_REACHED, EXIT_NOT_REACHED, EXIT_INPUT_ERROR = 0, 1, 2


def build_parser() -> argparse.ArgumentParser:
    """Return the command's argument parser."""
    parser = argparse.ArgumentParser(
        prog='workspace-pf-plan',
        description='Plan a scene file with the workspace potential-field planner.')
    parser.add_argument('scene', help='scene file (YAML, docs/SCENE_FORMAT.md)')
    parser.add_argument('--urdf', help='robot URDF (overrides the scene\'s robot.urdf)')
    parser.add_argument('--params', help='parameter YAML (ROS 2 ros__parameters form)')
    parser.add_argument('--package-path', action='append', default=[], metavar='DIR',
                        help='directory holding packages for package:// URIs (repeatable)')
    parser.add_argument('--output', help='write the plan result JSON here')
    parser.add_argument('--plot', help='draw the motion into this PNG file')
    parser.add_argument('--quiet', action='store_true', help='print nothing on success')
    return parser


def run(argv: Optional[List[str]] = None) -> int:
    """Run the command and return its exit code."""
    args = build_parser().parse_args(argv)
    try:
        params = PlannerParameters.from_yaml(args.params) if args.params else \
            PlannerParameters()
        scene = load_scene(args.scene)
        urdf = args.urdf or scene.urdf_path or params.urdf_path
        if not urdf:
            raise InputError('no robot: give --urdf, robot.urdf in the scene, or urdf_path in '
                             'the parameters')
        package_paths = tuple(args.package_path) + scene.package_paths
        model = RobotModel.from_urdf_file(urdf, package_paths)
        problem = resolve_problem(scene, model, params.planned_joints or None)
        for warning in problem.warnings:
            print(f'warning: {warning}', file=sys.stderr)
        disabled = parse_srdf_disabled_pairs(problem.srdf_text) if problem.srdf_text else ()
        robot = RobotGeometry(problem.model, disabled, params.self_collision,
                              seed=params.random_seed)
        world = CollisionWorld(robot, problem.obstacles)
        planner = Planner(world, params)
    except PlannerError as error:
        print(f'error: {error}', file=sys.stderr)
        if args.output:
            _write(args.output, input_error_result(error))
        return EXIT_INPUT_ERROR
    if problem.goal_pose is not None:
        result = planner.plan_pose(problem.start, problem.goal_pose)
    else:
        result = planner.plan(problem.start, problem.goal)
    if args.output:
        _write(args.output, result_to_dict(result))
    if args.plot:
        from .plotting import plot_result
        plot_result(args.plot, planner, result,
                    result.path[-1] if problem.goal is None else problem.goal)
    if not (args.quiet and result.reached):
        print(f'{result.status}: {result.message} (planning {result.planning_time * 1e3:.1f} '
              f'ms, min clearance {result.min_clearance:.4f} m)')
    return EXIT_REACHED if result.reached else EXIT_NOT_REACHED


def _write(path: str, document) -> None:
    with open(path, 'w', encoding='utf-8') as stream:
        json.dump(document, stream, indent=1)
        stream.write('\n')


def main(argv: Optional[List[str]] = None) -> None:
    """Run the command as the console script and exit with its code."""
    sys.exit(run(argv))


if __name__ == '__main__':
    main()
