#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Planning time of two checkouts side by side, alternating per problem.

Each checkout plans in a worker process of its own (its offline command, in-process, with
its own config/panda.yaml), loaded once; the problems go to the two workers in turn, the
order swapped every problem, so that the machine's drift (up to 2x within minutes) falls on
both alike. Prints the medians over the problems both reached (each problem's median over
the rounds) and the median of the per-problem ratios.

    python benchmarks/planning_ab.py --a . --b ../old-checkout --rounds 3 --per-type 6

The checkouts may be of any version whose offline command is ``workspace_pf_planner.cli``
(kernels loaded by ``planning.warmup`` or, before the package was split, ``planner``).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# Runs in the worker: plan each scene path read from stdin, print status and planning time.
WORKER = r'''
import json, os, sys, tempfile
repo = sys.argv[1]
sys.path.insert(0, repo)
from workspace_pf_planner import cli
try:
    from workspace_pf_planner.planning.warmup import load_compiled_kernels
except ImportError:
    from workspace_pf_planner.planner import load_compiled_kernels
load_compiled_kernels()
output = tempfile.mktemp(suffix='.json')
params = os.path.join(repo, 'config', 'panda.yaml')
print('ready', flush=True)
for line in sys.stdin:
    out, err = sys.stdout, sys.stderr
    sys.stdout = sys.stderr = open(os.devnull, 'w')
    try:
        cli.run([line.strip(), '--params', params, '--output', output, '--quiet'])
    finally:
        sys.stdout, sys.stderr = out, err
    with open(output, 'r', encoding='utf-8') as stream:
        result = json.load(stream)
    print(json.dumps({'status': result.get('status'), 'time': result.get('planning_time')}),
          flush=True)
'''


def start_worker(repo):
    """Start the worker of checkout ``repo`` with the running interpreter; wait until loaded."""
    worker = subprocess.Popen([sys.executable, '-c', WORKER, os.path.abspath(repo)],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                              cwd=repo)
    if worker.stdout.readline().strip() != 'ready':
        raise SystemExit(f'the worker of {repo} did not start')
    return worker


def plan(worker, scene):
    """Return the worker's result for one scene path."""
    worker.stdin.write(scene + '\n')
    worker.stdin.flush()
    return json.loads(worker.stdout.readline())


def main(argv=None):
    """Run the comparison; return an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--a', required=True, help='checkout A')
    parser.add_argument('--b', required=True, help='checkout B')
    parser.add_argument('--scenes', default=os.path.join(HERE, 'out', 'mbm_scenes'))
    parser.add_argument('--per-type', type=int, default=6)
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--json', help='write every result here')
    args = parser.parse_args(argv)
    with open(os.path.join(args.scenes, 'index.json'), 'r', encoding='utf-8') as stream:
        index = json.load(stream)
    scenes = [os.path.abspath(os.path.join(args.scenes, relative))
              for scene_type in index for relative in index[scene_type][:args.per_type]]
    workers = {'A': start_worker(args.a), 'B': start_worker(args.b)}
    results = {'A': {s: [] for s in scenes}, 'B': {s: [] for s in scenes}}
    for round_ in range(args.rounds):
        for i, scene in enumerate(scenes):
            for side in ('A', 'B') if (i + round_) % 2 == 0 else ('B', 'A'):
                results[side][scene].append(plan(workers[side], scene))
    for worker in workers.values():
        worker.stdin.close()
        worker.wait()
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as stream:
            json.dump(results, stream, indent=1)
    both = [s for s in scenes
            if all(r['status'] == 'reached' for side in 'AB' for r in results[side][s])]
    if not both:
        print('no problem reached by both')
        return 1
    medians = {side: {s: statistics.median(r['time'] for r in results[side][s]) for s in both}
               for side in 'AB'}
    a, b = (statistics.median(medians[side].values()) for side in 'AB')
    ratio = statistics.median(medians['A'][s] / medians['B'][s] for s in both)
    print(f'{len(both)} of {len(scenes)} problems reached by both in every round; '
          f'median A {a * 1e3:.0f} ms, B {b * 1e3:.0f} ms, A / B {a / b:.2f}; '
          f'per-problem median ratio {ratio:.2f}')
    for side in 'AB':
        reached = sum(r['status'] == 'reached' for s in scenes for r in results[side][s])
        print(f'{side}: reached {reached} of {len(scenes) * args.rounds}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
