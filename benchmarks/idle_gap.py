# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Time the Panda demo plan right after another, after 0.15 s of sleep and of spinning.

    python benchmarks/idle_gap.py [--rounds 12]

The node's goals arrive after idle time (node_latency.py waits 0.15 s after each trajectory,
a robot much longer); this shows what an idle CPU costs the next plan where it runs. One
process, one planner, rounds over the three modes, both directions of the demo scene each.
"""

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import robots  # noqa: E402

from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.planning.planner import Planner  # noqa: E402

MODES = ('back to back', 'after 0.15 s asleep', 'after 0.15 s spinning')


def pause(mode: str) -> None:
    """Nothing, sleep, or keep the CPU busy for 0.15 s."""
    if mode == MODES[1]:
        time.sleep(0.15)
    elif mode == MODES[2]:
        end = time.perf_counter() + 0.15
        while time.perf_counter() < end:
            pass


def main(argv=None):
    """Run the rounds; print one row per mode."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--rounds', type=int, default=12)
    args = parser.parse_args(argv)
    model, params = robots.panda_model(), robots.panda_params()
    start, goal, obstacles = robots.panda_scene()
    planner = Planner(CollisionWorld(RobotGeometry(model), obstacles), params)
    planner.plan(start, goal)  # warm-up: caches of the first plan
    times = {mode: [] for mode in MODES}
    for _ in range(args.rounds):
        for mode in MODES:
            for a, b in ((start, goal), (goal, start)):
                pause(mode)
                began = time.perf_counter()
                planner.plan(a, b)
                times[mode].append(time.perf_counter() - began)
    print(f'Panda demo plan, both directions, {args.rounds} rounds (load average '
          f'{" ".join(f"{x:.2f}" for x in os.getloadavg())})')
    print('| plan | median [ms] | 25th percentile [ms] | min [ms] |')
    print('|---|---|---|---|')
    for mode, values in times.items():
        print(f'| {mode} | {statistics.median(values) * 1e3:.0f} | '
              f'{np.percentile(values, 25) * 1e3:.0f} | {min(values) * 1e3:.0f} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
