# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Run the robustness tests and the load test; print the robustness tables of BENCHMARKS.md.

    scripts/run_tests.sh --version >/dev/null   # once: sets up the venv
    source scripts/ros_env.sh && .venv/bin/python benchmarks/robustness.py [--duration 60]

Runs test/test_robustness_inputs.py and test/test_robustness_faults.py with
ROBUSTNESS_COUNTS set (each test module writes how many inputs it generated and what each
injected fault did), then benchmarks/load_test.py for ``--duration`` seconds, and prints
Markdown.
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

REPO_ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

import load_test  # noqa: E402

PROPERTY_TESTS = {
    'joint_states': ('JointState on `joint_states`', 'mismatched lengths, empty, repeated and '
                     'unknown names, NaN/inf, 1001 and 100 000 joints'),
    'markers': ('Marker / MarkerArray on `obstacle(s)`', 'all 12 types and unknown ones, '
                'actions 0-4 and -1, zero/negative/NaN/inf/1e300 scales, zero, tiny, huge, '
                'NaN and non-unit quaternions, 0-10 001 points, 8 frames, 17 mesh URIs (good, '
                'oversized, too many triangles, garbage, empty, symlink out, missing, outside '
                'the allowed directory, `..`, http, /dev/zero)'),
    'goals': ('goal on `~/goal`', 'unknown, missing, repeated, empty names, wrong lengths, '
              'NaN/inf, outside limits, in collision with a box, free'),
    'robot_descriptions': ('String on `robot_description`', 'random text, truncated URDF, '
                           'no joints, missing package:// and file:// meshes, NaN limit, '
                           'no robot name, unknown parent link'),
    'scene_files': ('scene file (`scene.load_scene`)', 'random YAML trees and text, random '
                    'obstacle entries'),
    'parameter_files': ('parameter YAML (`PlannerParameters.from_yaml`)', 'random values '
                        'for every parameter, ROS and plain layouts, random YAML'),
}


def run_tests(counts_path):
    """Run the two robustness modules; returns (exit code, seconds)."""
    env = dict(os.environ, ROBUSTNESS_COUNTS=counts_path)
    start = time.monotonic()
    code = subprocess.call(
        [sys.executable, '-m', 'pytest', '-q', '-p', 'no:warnings',
         'test/test_robustness_inputs.py', 'test/test_robustness_faults.py'],
        cwd=REPO_ROOT, env=env, stdout=subprocess.DEVNULL)
    return code, time.monotonic() - start


def main():
    """Run everything and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=60.0, help='load duration [s]')
    args = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 90))
    with tempfile.TemporaryDirectory() as tmp:
        counts_path = os.path.join(tmp, 'counts.json')
        code, seconds = run_tests(counts_path)
        data = json.loads(Path(counts_path).read_text()) if os.path.isfile(counts_path) else {}
    print(f'## Generated inputs (tests {"passed" if code == 0 else "FAILED"}, '
          f'{seconds:.0f} s)\n')
    print('| input path | generated inputs | what was generated |')
    print('|---|---|---|')
    counts = data.get('test_robustness_inputs', {})
    for key, (path, what) in PROPERTY_TESTS.items():
        print(f'| {path} | {counts.get(key, 0)} | {what} |')
    print('\n## Injected faults\n')
    print('| fault | what the node did |')
    print('|---|---|')
    for fault, outcome in data.get('test_robustness_faults', {}).items():
        print(f'| {fault} | {outcome} |')
    figures = load_test.run(args.duration, 500)
    problems = load_test.judge(figures)
    sent, rate, got = figures['sent'], figures['rate_hz'], figures['node_received_by_last_goal']
    before = figures['sent_by_last_goal']
    print(f'\n## Load ({figures["duration_s"]:.0f} s)\n')
    print('| figure | value |')
    print('|---|---|')
    rows = [
        ('duration', f'{figures["duration_s"]} s'),
        ('joint states sent (in all; when the last goal went out) / taken by the node '
         '(when it accepted that goal)', f'{sent["joint_states"]} ({rate["joint_states"]} Hz)'
         f'; {before.get("joint_states", "?")} / {got["joint_states"]}'),
        ('MarkerArrays of 500 obstacles sent (in all; at the last goal) / taken',
         f'{sent["obstacles"]} ({rate["obstacles"]} Hz); {before.get("obstacles", "?")} / '
         f'{got["obstacle_messages"]}'),
        ('goals sent / answered', f'{sent["goals"]} ({rate["goals"]} Hz) / '
         f'{figures["goals_answered"]}'),
        ('final states', ', '.join(f'{k} {v}' for k, v in sorted(
            figures['final_states'].items()))),
        ('trajectories published / invalid / refused by the emulated controller',
         f'{figures["trajectories"]} / {figures["invalid_trajectories"]} / '
         f'{figures["controller_refusals"]}'),
        ('executions succeeded / aborted (the others pre-empted by the next goal)',
         f'{figures["executions"]["succeeded"]} / {figures["executions"]["aborted"]}'),
        ('goal-to-trajectory latency median / p95 (goal sent -> reached status received)',
         f'{figures["latency_ms"]["median"]} ms / {figures["latency_ms"]["p95"]} ms'),
        ('goal sent -> trajectory published by the node (published_at), median / p95',
         f'{figures["node_latency_ms"]["median"]} ms / {figures["node_latency_ms"]["p95"]} ms'),
        ('node CPU (of one core)', f'{figures["node_cpu_percent"]} %'),
        ('node RSS start / peak / growth in the 2nd half', f'{figures["rss_mb"]["start"]} / '
         f'{figures["rss_mb"]["peak"]} / {figures["rss_mb"]["second_half_growth"]} MB'),
        ('problems', ', '.join(problems) or 'none'),
    ]
    for name, value in rows:
        print(f'| {name} | {value} |')
    return 1 if code or problems else 0


if __name__ == '__main__':
    sys.exit(main())
