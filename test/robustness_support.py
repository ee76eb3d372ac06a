# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Helpers of the robustness tests: an in-process PlannerNode with recorded output."""

import json
import math
import os
from pathlib import Path
import threading
import time

import numpy as np
import rclpy
from rclpy.parameter import Parameter

from workspace_pf_planner import ros_conversions as conv
from workspace_pf_planner.planner_node import PlannerNode

REPO_ROOT = Path(__file__).resolve().parent.parent
TWO_LINK_URDF = REPO_ROOT / 'config' / 'two_link.urdf'
FINAL_STATES = ('reached', 'failed', 'rejected', 'preempted', 'stopped')


def robustness_domain() -> int:
    """The DDS domain of the robustness modules: 1..90 from the pid (test_planner_node: 101+)."""
    return 1 + os.getpid() % 90


class Recorder:
    """A publisher stand-in that records every message and forwards it to the real one."""

    def __init__(self, publisher):
        """Wrap ``publisher``."""
        self.publisher = publisher
        self.messages = []
        self.cond = threading.Condition()

    def publish(self, msg):
        """Record, then publish for real."""
        with self.cond:
            self.messages.append(msg)
            self.cond.notify_all()
        self.publisher.publish(msg)

    def wait_for(self, predicate, timeout):
        """Wait until ``predicate(messages)`` holds; returns whether it did."""
        with self.cond:
            return self.cond.wait_for(lambda: predicate(self.messages), timeout)


class LogRecorder:
    """A logger stand-in: records (level, message) and forwards to the node's logger."""

    def __init__(self, logger):
        """Wrap ``logger``."""
        self.logger = logger
        self.records = []
        self.lock = threading.Lock()

    def __getattr__(self, level):
        """``debug``, ``info``, ``warning``, ``error``, ``fatal`` record, then log."""
        def log(message):
            with self.lock:
                self.records.append((level, message))
            getattr(self.logger, level)(message)
        return log


class InProcessNode:
    """A PlannerNode on a real rclpy context whose statuses, trajectories and logs are kept.

    The test thread calls the callbacks directly, as the executor would, with real messages.
    """

    def __init__(self, context, **parameters):
        """Create the node with ``parameters`` overriding the defaults."""
        overrides = [Parameter(k, value=v) for k, v in parameters.items()]
        self.node = PlannerNode(context=context, parameter_overrides=overrides)
        self.status = Recorder(self.node._status_pub)
        self.trajectory = Recorder(self.node._trajectory_pub)
        self.node._status_pub = self.status
        self.node._trajectory_pub = self.trajectory
        self.log = LogRecorder(self.node._log._logger)
        self.node._log._logger = self.log

    def statuses(self, seq):
        """Status messages of goal ``seq``, as (state, values, message)."""
        out = []
        with self.status.cond:
            for msg in self.status.messages:
                values = conv.status_values(msg)
                if values['goal_id'] == str(seq):
                    out.append((values['state'], values, msg.message))
        return out

    def final(self, seq, timeout=10.0):
        """The final status (state, values, message) of goal ``seq``; fails on a timeout."""
        def done(_):
            return any(s[0] in FINAL_STATES for s in self.statuses(seq))
        assert self.status.wait_for(done, timeout), f'goal {seq} got no final status: ' \
            f'{self.statuses(seq)}'
        return [s for s in self.statuses(seq) if s[0] in FINAL_STATES][0]

    def wait_idle(self, timeout=10.0):
        """Wait until the planning thread has nothing to do and is not busy."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.node._lock:
                if self.node._description is None and self.node._pending is None and \
                        not self.node._working:
                    return
            time.sleep(0.005)
        raise AssertionError('the planning thread did not become idle')

    def destroy(self):
        """Stop the node's threads and destroy it."""
        self.node.destroy_node()


def init_context():
    """A fresh rclpy context on this module's loopback domain."""
    os.environ['ROS_DOMAIN_ID'] = str(robustness_domain())
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    context = rclpy.Context()
    rclpy.init(context=context)
    return context


def check_trajectory(msg, world, model, goal=None, tolerance=0.01, step=0.005):
    """Assert a JointTrajectory is timed, within limits and collision-free in ``world``.

    Straight segments between points are checked at joint steps of ``step`` [rad].
    """
    times = np.array([conv.duration_to_seconds(p.time_from_start) for p in msg.points])
    q = np.array([list(p.positions) for p in msg.points])
    assert len(times) >= 1 and times[0] == 0.0 and np.all(np.diff(times) > 0)
    assert np.all(np.isfinite(q))
    assert model.within_limits(q.min(axis=0)) and model.within_limits(q.max(axis=0))
    if goal is not None:
        assert np.linalg.norm(q[-1] - goal) <= tolerance + 1e-9
    for a, b in zip(q[:-1], q[1:]):
        steps = max(2, int(math.ceil(np.abs(b - a).max() / step)) + 1)
        for s in np.linspace(0.0, 1.0, steps):
            assert not world.in_collision(a + s * (b - a)), 'trajectory collides'


def record_counts(module: str, counts: dict) -> None:
    """Add a module's generated-input counts to $ROBUSTNESS_COUNTS (a JSON file), if set."""
    path = os.environ.get('ROBUSTNESS_COUNTS')
    if not path:
        return
    data = json.loads(Path(path).read_text()) if os.path.isfile(path) else {}
    data[module] = counts
    Path(path).write_text(json.dumps(data, indent=2, sort_keys=True))
