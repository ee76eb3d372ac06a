# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Goal-to-trajectory latency and resident size of the planner node, over real DDS.

    python benchmarks/node_latency.py [--goals 20] [--obstacles 1000] [--large-goals 2]
        [--finger-jitter 0.0] [--srdf]

Starts ``python -m workspace_pf_planner.ros.node --ros-args --params-file
config/panda.yaml -p urdf_path:=<example-robot-data panda.urdf> -p package_paths:=[<share>]``
as its own process (DDS domain from this pid, discovery on localhost only) and plays the rest
of the graph from this process: joint_states at 50 Hz, the Panda demo scene's obstacles
(config/panda_scene.yaml as a MarkerArray on ``obstacles``) and goals on ``~/goal``,
alternating between the scene's goal and start. The arm's joint states come from an emulated
joint_trajectory_controller (``EmulatedController``, one update per joint state) that
executes each trajectory; the next goal goes out once the arm is at rest, so every goal is a
real plan from the other end.

Latency is the time from just before ``goal.publish`` to the arrival of the JointTrajectory in
this process's callback; one warm-up goal (it builds the robot geometry) is shown apart. The
node's own ``planning_time`` comes from its final ``~/status``. Then ``--obstacles`` obstacles
(the scene's plus far-away boxes, 3-8 m from the base) are published, ``--large-goals`` goals
are planned among them, and the node's VmRSS (/proc/<pid>/status) is shown at each stage.
``--srdf`` gives the node the Panda's SRDF (``srdf_path``). ``--finger-jitter`` adds noise to
the held finger joints of every joint state, as a real gripper's encoder does: every goal then
finds its held joints moved.
"""

import argparse
import os
import statistics
import subprocess
import sys
import threading
import time

BENCHMARKS = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(BENCHMARKS)
os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 100)  # before rclpy; tests use 101..200
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
sys.path.insert(0, REPO)
sys.path.insert(0, BENCHMARKS)

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

import robots  # noqa: E402

from workspace_pf_planner.ros import conversions as conv  # noqa: E402
from workspace_pf_planner.ros.spinning import SpinningThread  # noqa: E402
from workspace_pf_planner.ros.visualization import obstacles_to_marker_array  # noqa: E402
from workspace_pf_planner.emulator.jtc_node import trajectory_from_msg  # noqa: E402
from workspace_pf_planner.emulator.jtc_rules import EmulatedController  # noqa: E402
from workspace_pf_planner.processes import stop_process  # noqa: E402

NODE = '/workspace_pf_planner'
FRAME = 'panda_link0'
FINALS = ('reached', 'failed', 'rejected', 'preempted')
WAIT = 60.0  # longest wait for one answer [s]
FINGERS = ('panda_finger_joint1', 'panda_finger_joint2')


class Client:
    """This process's side of the graph."""

    def __init__(self, context, state, finger_jitter=0.0):
        """Publishers, subscriptions and the 50 Hz joint-state thread."""
        self.node = rclpy.create_node('node_latency_benchmark', context=context)
        self.finger_jitter = finger_jitter
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        n = self.node
        self.state = dict(state)
        # The arm's controller: the planned joints (the fingers have a gripper of their own).
        self.controller = EmulatedController(
            tuple(robots.PANDA_JOINTS), np.array([state[n] for n in robots.PANDA_JOINTS]),
            0.02)
        self.joint_states = n.create_publisher(JointState, 'joint_states', 10)
        self.obstacles = n.create_publisher(MarkerArray, 'obstacles', reliable)
        self.goal = n.create_publisher(JointState, f'{NODE}/goal', reliable)
        self.cond = threading.Condition()
        self.statuses = []  # (receipt time [s, perf_counter], values)
        self.trajectories = []  # (receipt time, message)
        n.create_subscription(DiagnosticStatus, f'{NODE}/status', self._on_status, reliable)
        n.create_subscription(JointTrajectory, 'joint_trajectory', self._on_trajectory,
                              reliable)
        self.spinning = SpinningThread(context, [n])
        # Joint states from a plain thread, not an executor timer: rclpy's executor spends
        # milliseconds of Python per timer tick, and on 2 cores this measuring process then
        # took CPU from the node it measures (a robot's driver publishes from C++).
        self.publisher = threading.Thread(target=self._publish_states, daemon=True)
        self.publisher.start()

    def _publish_states(self):
        tick = time.monotonic()
        rng = np.random.default_rng(0)
        while self.node.context.ok():
            now = self.node.get_clock().now()
            with self.cond:
                measured = self.controller.command
                self.controller.update(now.nanoseconds * 1e-9)
                self.controller.steps.clear()  # not needed here
                self.state.update(zip(robots.PANDA_JOINTS, measured.positions.tolist()))
                state = dict(self.state)
            velocity = dict.fromkeys(state, 0.0)
            velocity.update(zip(robots.PANDA_JOINTS, measured.velocities.tolist()))
            for name in FINGERS:  # a gripper encoder's noise, when asked for
                state[name] += self.finger_jitter * rng.uniform(-1.0, 1.0)
            msg = JointState(name=list(state), position=list(state.values()),
                             velocity=[velocity[n] for n in state])
            msg.header.stamp = now.to_msg()
            try:
                self.joint_states.publish(msg)
            except Exception:  # the context is shutting down
                return
            tick += 0.02
            time.sleep(max(0.0, tick - time.monotonic()))

    def _on_status(self, msg):
        now = time.perf_counter()
        with self.cond:
            self.statuses.append((now, conv.status_values(msg), msg.message))
            self.cond.notify_all()

    def _on_trajectory(self, msg):
        now = time.perf_counter()
        clock = self.node.get_clock().now().nanoseconds * 1e-9
        with self.cond:
            self.controller.receive(trajectory_from_msg(msg), clock)
            self.trajectories.append((now, msg))
            self.cond.notify_all()

    def wait(self, predicate, timeout):
        """Wait until ``predicate()`` (under the lock) holds; returns it."""
        with self.cond:
            return self.cond.wait_for(predicate, timeout)

    def wait_at_rest(self):
        """Wait until the controller has run its trajectory to the end and the arm is still."""
        deadline = time.monotonic() + WAIT
        while time.monotonic() < deadline:
            with self.cond:
                done = self.controller.finished(self.node.get_clock().now().nanoseconds * 1e-9)
                still = float(np.max(np.abs(self.controller.command.velocities))) < 1e-9
            if done and still:
                return
            time.sleep(0.02)

    def away(self, a, b):
        """Return whichever of goals ``a`` and ``b`` is farther from the published state."""
        with self.cond:
            def distance(goal):
                return sum((self.state[n] - v) ** 2 for n, v in goal.items())
            return a if distance(a) >= distance(b) else b

    def run_goal(self, goal):
        """Send one goal; returns (latency [s] or None, final status values, accepted values).

        After a trajectory, it waits until the emulated arm has executed it and is at rest.
        """
        with self.cond:
            status_mark, trajectory_mark = len(self.statuses), len(self.trajectories)
        message = JointState(name=list(goal), position=list(goal.values()))
        sent = time.perf_counter()
        self.goal.publish(message)

        def final():
            return [s for s in self.statuses[status_mark:] if s[1].get('state') in FINALS]
        if not self.wait(final, WAIT):
            return None, {'state': 'no answer'}, {}
        with self.cond:
            values = final()[0][1]
            accepted = next((s[1] for s in self.statuses[status_mark:]
                             if s[1].get('state') == 'accepted'), {})
        latency = None
        if values.get('state') == 'reached':
            if self.wait(lambda: len(self.trajectories) > trajectory_mark, WAIT):
                with self.cond:
                    received, trajectory = self.trajectories[trajectory_mark]
                    latency = received - sent
                self.wait_at_rest()
        # Let a few joint states at the new position reach the node before the next goal.
        time.sleep(0.15)
        return latency, values, accepted


def node_rss(pid):
    """Return VmRSS and VmHWM of the node process [MiB]."""
    return robots.rss_bytes(pid) / 2**20, robots.peak_rss_bytes(pid) / 2**20


def percentile(values, fraction):
    """Nearest-rank percentile of a list (fraction in [0, 1])."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, int(np.ceil(fraction * len(ordered))) - 1))]


def wait_accepting(client, goal, obstacles, markers, deadline):
    """Warm up: resend obstacles and one goal until the node plans it with every obstacle."""
    while time.monotonic() < deadline:
        client.obstacles.publish(markers)
        time.sleep(0.3)
        latency, values, accepted = client.run_goal(goal)
        entries = int(accepted.get('obstacle_entries', -1) or -1)
        if values.get('state') == 'rejected' and values.get('status') in (
                'no_robot_model', 'no_joint_state', 'stale_joint_state'):
            time.sleep(0.5)
            continue
        if entries == obstacles:
            return latency, values
        print(f'warm-up: node saw {entries} of {obstacles} obstacles '
              f'({values.get("state")}); again', flush=True)
    raise SystemExit('node_latency: the node did not take a goal in time')


def main(argv=None):
    """Run the benchmark; prints tables."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--goals', type=int, default=20, help='timed goals on the demo scene')
    parser.add_argument('--obstacles', type=int, default=1000,
                        help='obstacles published for the memory measurement')
    parser.add_argument('--large-goals', type=int, default=2,
                        help='goals planned among --obstacles obstacles')
    parser.add_argument('--srdf', action='store_true',
                        help="give the node example-robot-data's panda.srdf (srdf_path): "
                        'its disabled link pairs are not checked, as with MoveIt')
    parser.add_argument('--finger-jitter', type=float, default=0.0,
                        help='noise added to the (held) finger joints of every joint state, '
                        'as a gripper encoder gives [m]')
    args = parser.parse_args(argv)
    start, goal, scene_obstacles = robots.panda_scene()
    a = dict(zip(robots.PANDA_JOINTS, start.tolist()))
    b = dict(zip(robots.PANDA_JOINTS, goal.tolist()))
    state = dict(a, panda_finger_joint1=0.02, panda_finger_joint2=0.02)  # the scene's fixed
    command = [sys.executable, '-m', 'workspace_pf_planner.ros.node', '--ros-args',
               '--params-file', os.path.join(robots.CONFIG, 'panda.yaml'),
               '-p', f'urdf_path:={robots.PANDA_URDF}',
               '-p', f'package_paths:=[{robots.SHARE}]']
    if args.srdf:
        command += ['-p', f'srdf_path:={robots.PANDA_SRDF}']
    env = dict(os.environ)
    env['PYTHONPATH'] = REPO + (os.pathsep + env['PYTHONPATH'] if env.get('PYTHONPATH')
                                else '')
    log_path = f'/tmp/node_latency_{os.getpid()}.log'
    log = open(log_path, 'w')
    began = time.monotonic()
    node = subprocess.Popen(command, env=env, cwd=REPO, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    client = Client(context, state, args.finger_jitter)
    scene_markers = obstacles_to_marker_array(scene_obstacles, FRAME, ns='scene')
    try:
        print(f'# Node latency (node pid {node.pid}, DDS domain {os.environ["ROS_DOMAIN_ID"]}, '
              f'{os.cpu_count()} cores, load average '
              f'{" ".join(f"{x:.2f}" for x in os.getloadavg())}; node log {log_path})',
              flush=True)
        while client.obstacles.get_subscription_count() == 0:
            if time.monotonic() - began > WAIT or node.poll() is not None:
                raise SystemExit(f'node_latency: the node did not start (see {log_path})')
            time.sleep(0.05)
        rss_idle = node_rss(node.pid)
        warm_latency, warm = wait_accepting(client, b, len(scene_obstacles), scene_markers,
                                            time.monotonic() + WAIT)
        print(f'node up after {time.monotonic() - began:.1f} s; warm-up goal: {warm["state"]}'
              f', planning_time {float(warm.get("planning_time", "nan")) * 1e3:.0f} ms, '
              f'latency {(warm_latency or float("nan")) * 1e3:.0f} ms', flush=True)
        rss_scene = node_rss(node.pid)
        latencies, planning, states = [], [], []
        for _ in range(args.goals):
            latency, values, _ = client.run_goal(client.away(a, b))
            states.append(values.get('state'))
            if latency is not None:
                latencies.append(latency)
                planning.append(float(values['planning_time']))
        rss_after = node_rss(node.pid)
        print(f'\n## Latency: Panda demo scene ({len(scene_obstacles)} obstacles), '
              f'config/panda.yaml, {args.goals} goals alternating goal/start\n')
        print('| measure | median [ms] | p95 [ms] | min [ms] | max [ms] |')
        print('|---|---|---|---|---|')
        for label, values in (('goal published -> JointTrajectory received', latencies),
                              ('node planning_time (~/status)', planning),
                              ('latency - planning_time (DDS, conversions, '
                               'publishing)', [x - y for x, y in zip(latencies, planning)])):
            if values:
                print(f'| {label} | {statistics.median(values) * 1e3:.0f} | '
                      f'{percentile(values, 0.95) * 1e3:.0f} | {min(values) * 1e3:.0f} | '
                      f'{max(values) * 1e3:.0f} |')
        print(f'\nreached {states.count("reached")} of {args.goals}'
              + ('' if states.count('reached') == args.goals else f' (states {states})'))
        with client.cond:
            refusals = [r.reason for r in client.controller.refusals]
        print(f'trajectories refused by the emulated controller: {len(refusals)}'
              + (f' ({refusals[0]})' if refusals else ''))

        far = robots.far_boxes(max(0, args.obstacles - len(scene_obstacles)))
        large = obstacles_to_marker_array(scene_obstacles + far, FRAME, ns='scene')
        began_large = time.perf_counter()
        _, warm_large = wait_accepting(client, client.away(a, b), len(large.markers), large,
                                       time.monotonic() + WAIT)
        large_results = [(time.perf_counter() - began_large, warm_large)]
        for _ in range(args.large_goals - 1):
            sent = time.perf_counter()
            _, values, _ = client.run_goal(client.away(a, b))
            large_results.append((time.perf_counter() - sent, values))
        rss_large = node_rss(node.pid)
        print(f'\n{len(large.markers)} obstacles: '
              + '; '.join(f'{v.get("state")} ({v.get("status")}), planning_time '
                          f'{float(v.get("planning_time", "nan")):.2f} s'
                          for _, v in large_results))
        print('\n## Node resident size (VmRSS of /proc/<pid>/status)\n')
        print('| after | VmRSS [MiB] | VmHWM (peak) [MiB] |')
        print('|---|---|---|')
        for label, (rss, peak) in (
                ('started (subscriptions matched), no goal yet', rss_idle),
                (f'warm-up goal among the {len(scene_obstacles)} scene obstacles', rss_scene),
                (f'{args.goals} more goals', rss_after),
                (f'{len(large.markers)} obstacles published, {args.large_goals} goals',
                 rss_large)):
            print(f'| {label} | {rss:.1f} | {peak:.1f} |')
    finally:
        client.spinning.stop()
        client.node.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_process(node)
        log.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
