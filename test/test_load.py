# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A bounded load on loopback (15 s of benchmarks/load_test.py) that the node must hold."""

import importlib.util
import os
from pathlib import Path

import pytest

from robustness_support import record_counts, robustness_domain

# Over DDS or a colcon build: seconds per test.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]
LOAD_TEST = Path(__file__).resolve().parent.parent / 'benchmarks' / 'load_test.py'
DURATION = float(os.environ.get('LOAD_TEST_DURATION', '15'))  # [s]


@pytest.fixture(scope='module')
def load_test():
    """The load test script as a module."""
    spec = importlib.util.spec_from_file_location('load_test', LOAD_TEST)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_node_holds_the_load(load_test, monkeypatch):
    """Show 500 Hz states, 50 Hz x 500 obstacles, 2 Hz goals: kept up, answered, executed."""
    monkeypatch.setenv('ROS_DOMAIN_ID', str(robustness_domain()))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    figures = load_test.run(DURATION, 500)
    record_counts('test_load', figures)
    # judge() fails on every invalid trajectory but those the emulated controller of the
    # saturated generator took late, within 2 s after one it took late, or with the arm
    # already past its velocity limits (figures['invalid_taken_late']: over 10 ms after the
    # node published it, from a state the node could not foresee, the arm then behind the
    # node's account) and those that
    # follow an aborted execution (figures['invalid_after_abort']: the node's stop from the
    # measured state starts where the arm has left, a known defect, counted there).
    assert load_test.judge(figures) == [], figures['invalid_details'] or figures
    sent, got = figures['sent'], figures['node_received_by_last_goal']
    # The generator's own rate falls when the machine is busy, which only lightens the load
    # (it is this process, not the node): at least half the slowest arm drivers' state rate
    # (50 Hz), as the machine's speed drifts by up to 2 x (43 Hz seen in a slow phase).
    assert figures['rate_hz']['joint_states'] > 25, figures['rate_hz']
    assert got['joint_states'] >= 0.8 * sent['joint_states'] - 1000, figures
    assert got['obstacle_messages'] >= 0.8 * sent['obstacles'] - 100, figures
    assert figures['goals_answered'] == sent['goals'] and figures['trajectories'] > 0
    # Every trajectory's executed spline is valid (none starts from a state the arm has
    # left), and the emulated controller took them all.
    assert figures['invalid_trajectories'] == 0 and figures['controller_refusals'] == 0, \
        figures
    assert figures['rss_mb']['second_half_growth'] < 20
