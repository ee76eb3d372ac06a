# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The node under a 30 Hz stream of 300k-point clouds while it plans a goal every 2 s.

The node runs as its own process (``python -m workspace_pf_planner.ros.node``, the two-link
arm of config/two_link.yaml), the emulated joint_trajectory_controller as another (it executes
the trajectories and publishes joint states at 100 Hz); this process publishes the clouds
(the demo's ball and a floor beyond the arm's reach, sampled densely with 2 mm noise, 300k points,
serialized once and sent as bytes) and the goals (alternating between two), and prints:
every plan's outcome, each reached trajectory verified against the exact ball and floor
(straight moves between its points, 20 samples each), the node's resident memory over time,
the cloud intake time the node reports, and the clouds sent against the clouds it took (a
best-effort depth-1 subscription: the rest are dropped, never queued).

    python benchmarks/pointcloud_stream.py --duration 60
"""

import argparse
import datetime
import os
import statistics
import subprocess
import sys
import threading
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
import rclpy  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import JointState, PointCloud2, PointField  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.shapes import Obstacle  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.model.robot_model import RobotModel  # noqa: E402
from workspace_pf_planner.model.transforms import pose_matrix  # noqa: E402
from workspace_pf_planner.processes import stop_process  # noqa: E402
from workspace_pf_planner.ros import conversions as conv  # noqa: E402
from workspace_pf_planner.ros.spinning import SpinningThread  # noqa: E402

URDF = os.path.join(REPO, 'config', 'two_link.urdf')
NODE = '/workspace_pf_planner'
JOINTS = ['joint1', 'joint2']
GOALS = ([1.6, -0.6], [0.0, 0.0])
BALL = Obstacle('ball', 'sphere', pose_matrix([1.7, 1.0, 0.0]), radius=0.2)
FLOOR_Z = -2.5
FLOOR = Obstacle('floor', 'box', pose_matrix([0.0, 0.0, FLOOR_Z - 0.05]), size=(6.0, 6.0, 0.1))


def scene_points(count, rng):
    """Return ``count`` points (N, 3) float32: a third on the ball, the rest on a far floor.

    The floor (2.5 m below the base) is beyond the arm's reach: the voxel pass drops it.
    """
    on_ball = count // 3
    directions = rng.normal(size=(on_ball, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    ball = BALL.T_world_obstacle[:3, 3] + BALL.radius * directions
    floor = np.column_stack([rng.uniform(-3.0, 3.0, count - on_ball),
                             rng.uniform(-3.0, 3.0, count - on_ball),
                             np.full(count - on_ball, FLOOR_Z)])
    points = np.vstack([ball, floor]) + rng.normal(0.0, 0.002, (count, 3))
    return points.astype(np.float32)


def cloud_bytes(points):
    """Return a serialized PointCloud2 of (N, 3) points (x, y, z float32 in 16-byte points)."""
    records = np.zeros((len(points), 4), np.float32)
    records[:, :3] = points
    msg = PointCloud2()
    msg.header.frame_id = 'base_link'
    msg.height, msg.width = 1, len(points)
    msg.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, n in enumerate('xyz')]
    msg.point_step, msg.row_step, msg.is_dense = 16, 16 * len(points), True
    msg.data = records.tobytes()
    return serialize_message(msg)


def rss_mb(pid):
    """Return a process's resident memory [MB]."""
    with open(f'/proc/{pid}/status', encoding='ascii') as stream:
        for line in stream:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    return float('nan')


class Client:
    """Clouds out at a fixed rate, goals out, statuses and trajectories in."""

    def __init__(self, context, clouds, rate):
        self.node = rclpy.create_node('pointcloud_stream', context=context)
        self.cloud_pub = self.node.create_publisher(
            PointCloud2, 'pointcloud', QoSProfile(depth=1,
                                                  reliability=ReliabilityPolicy.BEST_EFFORT))
        self.goal_pub = self.node.create_publisher(JointState, f'{NODE}/goal', 10)
        self.lock = threading.Lock()
        self.statuses, self.trajectories = [], []
        self.node.create_subscription(DiagnosticStatus, f'{NODE}/status', self._status, 100)
        self.node.create_subscription(JointTrajectory, 'joint_trajectory', self._trajectory, 10)
        self.clouds, self.rate, self.sent = clouds, rate, 0
        self.streaming = False
        self.spinning = SpinningThread(context, [self.node])
        self.cloud_thread = threading.Thread(target=self._stream, daemon=True)
        self.cloud_thread.start()

    def _status(self, msg):
        with self.lock:
            self.statuses.append((time.monotonic(), conv.status_values(msg), msg.message))

    def _trajectory(self, msg):
        with self.lock:
            self.trajectories.append(msg)

    def _stream(self):
        period, next_at = 1.0 / self.rate, time.monotonic()
        while True:
            if self.streaming:
                self.cloud_pub.publish(self.clouds[self.sent % len(self.clouds)])
                self.sent += 1
            next_at += period
            time.sleep(max(0.0, next_at - time.monotonic()))

    def send_goal(self, goal):
        """Publish a goal."""
        self.goal_pub.publish(JointState(name=JOINTS, position=list(goal)))


def verified(world, trajectory, samples=20):
    """Return whether every straight move between a trajectory's points misses ``world``."""
    positions = np.array([p.positions for p in trajectory.points])
    return all(world.first_collision(a + (b - a) * np.linspace(0, 1, samples)[:, None]) < 0
               for a, b in zip(positions[:-1], positions[1:]))


def main(argv=None):
    """Run the stream; print the table; return an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=60.0)
    parser.add_argument('--points', type=int, default=300_000)
    parser.add_argument('--rate', type=float, default=30.0)
    parser.add_argument('--goal-period', type=float, default=2.0)
    parser.add_argument('--log', default='/tmp/pointcloud_stream_node.log')
    parser.add_argument('--dds-profile', default='',
                        help='a Fast DDS XML profile for every process, e.g. '
                        'config/fastdds_large_messages.xml')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if args.dds_profile:
        os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = os.path.abspath(args.dds_profile)
    rng = np.random.default_rng(0)
    clouds = [cloud_bytes(scene_points(args.points, rng)) for _ in range(4)]
    env = dict(os.environ, PYTHONPATH=REPO)
    log = open(args.log, 'w')
    node = subprocess.Popen(
        [sys.executable, '-m', 'workspace_pf_planner.ros.node', '--ros-args', '--params-file',
         os.path.join(REPO, 'config', 'two_link.yaml'), '-p', f'urdf_path:={URDF}'],
        env=env, cwd=REPO, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    robot = subprocess.Popen(
        [sys.executable, '-m', 'workspace_pf_planner.emulator.jtc_node', '--ros-args',
         '-p', 'joints:=["joint1", "joint2"]', '-p', 'initial_positions:=[0.0, 0.0]',
         '-p', 'state_rate:=100.0'], env=env, cwd=REPO, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL, start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    client = Client(context, clouds, args.rate)
    try:
        # The node plans once it has the robot, a state and its kernels.
        deadline = time.monotonic() + 300.0
        while True:
            client.send_goal(GOALS[1])
            time.sleep(2.0)
            with client.lock:
                if any(v['state'] == 'reached' for _, v, _ in client.statuses):
                    break
            if time.monotonic() > deadline or node.poll() is not None:
                print('the node never planned; see', args.log)
                return 1
        with client.lock:
            client.statuses.clear()
            client.trajectories.clear()
        client.streaming = True
        began = time.monotonic()
        rss, goals_sent = [(0.0, rss_mb(node.pid))], 0
        next_goal = began + 1.0
        while time.monotonic() - began < args.duration:
            now = time.monotonic()
            if now >= next_goal:
                client.send_goal(GOALS[goals_sent % 2])
                goals_sent += 1
                next_goal += args.goal_period
            if now - began >= len(rss):
                rss.append((now - began, rss_mb(node.pid)))
            time.sleep(0.05)
        client.streaming = False
        sent = client.sent
        time.sleep(10.0)  # the last plans finish
        with client.lock:
            statuses, trajectories = list(client.statuses), list(client.trajectories)
    finally:
        client.spinning.stop()
        client.node.destroy_node()
        stop_process(robot)
        stop_process(node)
        log.close()
    model = RobotModel.from_urdf_file(URDF)
    truth = CollisionWorld(RobotGeometry(model), [BALL, FLOOR])
    finals = {}
    accepted = [v for _, v, _ in statuses if v['state'] == 'accepted']
    for _, values, message in statuses:
        if values['state'] in ('reached', 'failed', 'rejected', 'preempted'):
            finals.setdefault(values['goal_id'], (values['state'], values.get('status', ''),
                                                  message))
    outcome = {}
    for state, _, _ in finals.values():
        outcome[state] = outcome.get(state, 0) + 1
    plans = [v for _, v, _ in statuses if v['state'] == 'reached']
    planning = [float(v['planning_time']) for v in plans]
    checked = [verified(truth, t) for t in trajectories if len(t.points) > 1]
    intake = [1e3 * float(v['cloud_intake_time']) for v in accepted if 'cloud_intake_time' in v]
    taken = max((int(v['clouds_received']) for v in accepted), default=0)
    first_taken = min((int(v['clouds_received']) for v in accepted), default=0)
    commit = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=REPO,
                            capture_output=True, text=True).stdout.strip()
    profile = f' --dds-profile {args.dds_profile}' if args.dds_profile else ''
    print(f'python benchmarks/pointcloud_stream.py --duration {args.duration:g}{profile}  '
          f'({datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, commit '
          f'{commit}, load {os.getloadavg()[0]:.1f})')
    print(f'{args.points} points per cloud at {args.rate:g} Hz for {args.duration:g} s, a goal '
          f'every {args.goal_period:g} s; cloud boxes (last): '
          f'{accepted[-1].get("cloud_boxes") if accepted else "-"}')
    print('| quantity | value |')
    print('|---|---|')
    print(f'| goals sent / with a final status | {goals_sent} / {len(finals)} |')
    print(f'| outcomes | {", ".join(f"{k} {v}" for k, v in sorted(outcome.items()))} |')
    if planning:
        print(f'| planning time median / max [ms] | {1e3 * statistics.median(planning):.0f} / '
              f'{1e3 * max(planning):.0f} |')
    print(f'| trajectories verified free against the exact ball and floor | '
          f'{sum(checked)} / {len(checked)} |')
    print(f'| clouds sent / taken by the node (between the first and last goal) | {sent} / '
          f'{taken - first_taken} (the rest replaced in the depth-1 queue or lost in transport) |')
    if intake:
        print(f'| cloud intake time, as the goals\' statuses report it, median / max [ms] | '
              f'{statistics.median(intake):.1f} / {max(intake):.1f} ({len(intake)} samples) |')
    print(f'| node RSS at start / 30 s / end [MB] | {rss[0][1]:.0f} / '
          f'{rss[min(30, len(rss) - 1)][1]:.0f} / {rss[-1][1]:.0f} |')
    print(f'| node RSS every 10 s [MB] | '
          f'{", ".join(f"{m:.0f}" for _, m in rss[::10])} |')
    failures = [f for f in finals.values() if f[0] != 'reached']
    for state, status, message in failures[:5]:
        print(f'  {state} {status}: {message[:160]}')
    return 0 if all(checked) else 1


if __name__ == '__main__':
    sys.exit(main())
