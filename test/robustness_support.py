# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Helpers of the robustness tests: an in-process PlannerNode with recorded output."""

import json
import os
from pathlib import Path
import threading
import time

from builtin_interfaces.msg import Time as TimeMsg
import numpy as np
import rclpy
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from workspace_pf_planner.emulator.jtc_node import trajectory_from_msg
from workspace_pf_planner.emulator.jtc_rules import EmulatedController
from workspace_pf_planner.execution.interpolation import KinematicState
from workspace_pf_planner.ros import conversions as conv
from workspace_pf_planner.ros.node import PlannerNode

REPO_ROOT = Path(__file__).resolve().parent.parent
TWO_LINK_URDF = REPO_ROOT / 'config' / 'two_link.urdf'
FINAL_STATES = ('reached', 'failed', 'rejected', 'preempted', 'stopped')


def robustness_domain() -> int:
    """Return the DDS domain of the robustness modules.

    $ROBUSTNESS_DOMAIN_ID when set (a machine shared by several runs gives each its own),
    else 1..90 from the pid (test_planner_node: 101+), never the robot's $ROS_DOMAIN_ID.
    """
    if os.environ.get('ROBUSTNESS_DOMAIN_ID'):
        return int(os.environ['ROBUSTNESS_DOMAIN_ID'])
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


def executed_samples(msg, start, step=0.005):
    """Return times (K,), positions and velocities (K, n) of the spline a controller runs.

    The controller at ``start`` (a KinematicState) when it takes ``msg`` interpolates its
    quintics from there; consecutive samples differ by at most ``step`` [rad] in every joint.
    """
    trajectory = conv.msg_to_trajectory(msg)
    duration = trajectory.duration
    count = 64
    while True:
        ts = np.union1d(np.linspace(0.0, duration, count), trajectory.times)
        q, v, _ = trajectory.sample_many(ts, start)
        if np.abs(np.diff(q, axis=0)).max(initial=0.0) <= step or count > 200_000:
            return ts, q, v
        count *= 4


def check_trajectory(msg, world, model, goal=None, start=None, tolerance=0.01, step=0.005,
                     velocity_scaling=1.0):
    """Assert the motion a controller makes of a JointTrajectory is valid in ``world``.

    The message: stamp 0, first point after time 0, strictly increasing times, quintic
    points ending at rest (at ``goal`` within ``tolerance`` when given). The spline the
    controller runs from ``start`` (a KinematicState; at rest at the first point's
    positions when None) is sampled densely: within the position and velocity limits and
    free of collisions at every sample.

    Returns:
        The dense (times, positions, velocities) samples.
    """
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 0), 'stamp 0: start now'
    trajectory = conv.msg_to_trajectory(msg)
    times = trajectory.times
    assert times[0] > 0.0 and np.all(np.diff(times) > 0), times
    assert trajectory.degree == 5, 'positions, velocities and accelerations'
    assert np.all(np.isfinite(trajectory.positions))
    np.testing.assert_allclose(trajectory.velocities[-1], 0.0, atol=1e-12)
    if goal is not None:
        assert np.linalg.norm(trajectory.positions[-1] - goal) <= tolerance + 1e-9
    if start is None:
        start = KinematicState.at_rest(trajectory.positions[0])
    ts, q, v = executed_samples(msg, start, step)
    assert all(model.within_limits(c, 1e-9) for c in q), 'positions beyond the limits'
    limit = model.velocity_limits * velocity_scaling
    assert np.all(np.abs(v) <= limit * 1.001 + 1e-9), 'velocities beyond the limits'
    assert not any(world.in_collision(c) for c in q), 'the executed motion collides'
    return ts, q, v


def check_executed(steps, model, since=0.0):
    """Assert an emulated controller's commands from ``since`` [s] never jump.

    Each command is within the limits, and consecutive commands differ by no more than the
    velocity limits allow over the time between them (the arm follows them exactly).
    """
    steps = [s for s in steps if s.time >= since]
    assert len(steps) >= 2, 'no commands recorded'
    t = np.array([s.time for s in steps])
    q = np.array([s.positions for s in steps])
    v = np.array([s.velocities for s in steps])
    assert all(model.within_limits(c, 1e-9) for c in q), 'commanded beyond the limits'
    assert np.all(np.abs(v) <= model.velocity_limits * 1.001 + 1e-9), 'commanded too fast'
    # Samples one period ahead of irregular cycles: allow the next cycle's period too.
    allowed = model.velocity_limits * (np.diff(t)[:, None] + 0.01) * 1.001 + 1e-9
    assert np.all(np.abs(np.diff(q, axis=0)) <= allowed), 'the command jumps'


def execute(node, msg, start, published_at, joints, period=0.01):
    """Run ``msg`` on an emulated controller at rest at ``start``; feed its states to ``node``.

    The controller (``EmulatedController``) takes the message at ``published_at`` (the node
    clock, from the 'reached' status) and runs to its end and a few cycles beyond, in real
    time on the node's clock; each cycle's state goes to the node's joint-state callback,
    stamped with the cycle's time, as a joint_state_broadcaster publishes it.

    Returns:
        The controller, with its refusals and command steps.
    """
    controller = EmulatedController(tuple(joints), np.asarray(start, dtype=float), period)
    now = published_at
    controller.receive(trajectory_from_msg(msg), now)
    extra = 20  # cycles at rest after the end
    while extra > 0:
        now += period
        time.sleep(max(0.0, now - node.get_clock().now().nanoseconds * 1e-9))
        measured = controller.command
        controller.update(now)
        state = JointState(name=list(joints), position=measured.positions.tolist(),
                           velocity=measured.velocities.tolist())
        state.header.stamp = TimeMsg(sec=int(now), nanosec=int(round((now % 1.0) * 1e9)) %
                                     1_000_000_000)
        node._on_joint_state(state)
        if controller.finished(now):
            extra -= 1
    return controller


def record_counts(module: str, counts: dict) -> None:
    """Add a module's generated-input counts to $ROBUSTNESS_COUNTS (a JSON file), if set."""
    path = os.environ.get('ROBUSTNESS_COUNTS')
    if not path:
        return
    data = json.loads(Path(path).read_text()) if os.path.isfile(path) else {}
    data[module] = counts
    Path(path).write_text(json.dumps(data, indent=2, sort_keys=True))
