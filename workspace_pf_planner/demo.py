# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The demo: the planner node over real DDS, an emulated controller, obstacles and one goal.

``python -m workspace_pf_planner.demo [--robot two_link|planar_polygon|panda]`` starts the
planner node as its own process, then plays the rest of the graph in this process: the robot's
description (``robot_description`` and, for the Panda, its SRDF on
``robot_description_semantic``), the robot itself as an emulated Jazzy
joint_trajectory_controller (``emulator.jtc_node``: it refuses what that controller refuses,
executes the published ``joint_trajectory`` as it interpolates it and publishes
``joint_states``), an obstacle publisher (the scene's obstacles as a MarkerArray) and a goal
sender. It prints what happens and any refusal, draws the motion into a PNG and the joint
positions and velocities the controller commanded into a second one, and ends by itself; the
exit code is 0 only when the robot reached the goal.

``--pose`` sends the goal as a pose of the tool instead (``~/pose_goal``, a PoseStamped of
the last attractive link, e.g. ``panda_hand_tcp``), which the node reaches without inverse
kinematics: the tool's orientation at the scene's goal configuration, at
``POSE_POSITIONS`` (the Panda's: beyond the post, so that the hand's straight way there is
blocked). The summary then gives the
target pose, the pose the arm reached (by this process's forward kinematics of the
controller's final command) and their errors, and the pictures add the tool's target.
"""

import argparse
import os
from pathlib import Path
import subprocess
import sys
import sysconfig
import threading
import time
from typing import Callable, Dict, List, NamedTuple, Optional

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
import numpy as np
import rclpy
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from .ros import conversions as conv
from .ros.spinning import SpinningThread
from .ros.visualization import obstacles_to_marker_array
from .emulator.jtc_node import ControllerEmulator
from .processes import stop_process
from .model.robot_model import RobotModel
from .params import PlannerParameters
from .planning.pose_goal import (DEFAULT_ORIENTATION_TOLERANCE, DEFAULT_POSITION_TOLERANCE,
                                 matrix_quaternion, PoseGoal)
from .scene import load_scene, resolve_problem

NODE = '/workspace_pf_planner'
ROBOTS = {
    # robot: (URDF in config/ or None for the Panda, parameters, scene, planar)
    'two_link': ('two_link.urdf', 'two_link.yaml', 'demo_scene.yaml', True),
    'planar_polygon': ('planar_polygon.urdf', 'planar_polygon.yaml',
                       'planar_polygon_scene.yaml', True),
    'panda': (None, 'panda.yaml', 'panda_scene.yaml', False),
}
PANDA_URDF = Path('example-robot-data', 'robots', 'panda_description', 'urdf', 'panda.urdf')
# --pose: where the tool goes (in the planning frame [m]), with the orientation it has at the
# scene's goal configuration; robots not named here take the position there too. The
# Panda's hand, moved straight from its start pose to this one, would sweep through the post.
POSE_POSITIONS = {'panda': (0.62, 0.3, 0.3)}
STATE_RATE = 250.0  # the emulated controller's update rate and its joint states [Hz]
OTHER_STATE_RATE = 10.0  # joint states of the joints no controller moves (fingers) [Hz]


def config_dir() -> Path:
    """config/ of the source tree, else the installed package share."""
    source = Path(__file__).resolve().parent.parent / 'config'
    if (source / 'two_link.yaml').is_file():
        return source
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('workspace_pf_planner')) / 'config'


def find_panda() -> (Path, Path):
    """example-robot-data's panda.urdf and the share directory its package:// URIs need."""
    roots = [Path(p) for p in sys.path if p] + [
        Path(sysconfig.get_paths()[k]) for k in ('purelib', 'platlib')]
    for root in roots:
        share = root / 'cmeel.prefix' / 'share'
        if (share / PANDA_URDF).is_file():
            return share / PANDA_URDF, share
    raise SystemExit('demo: example-robot-data\'s panda.urdf not found (pip install '
                     'example-robot-data, see requirements.txt)')


class PoseTarget(NamedTuple):
    """The tool's pose a ``--pose`` demo sends, in the planning frame."""

    link: str
    T_world_link: np.ndarray  # (4, 4)
    goal: PoseGoal

    def message(self, frame: str) -> PoseStamped:
        """Return the PoseStamped the node takes on ``~/pose_goal``."""
        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.pose = conv.matrix_to_pose(self.T_world_link)
        return msg

    def describe(self, T: np.ndarray) -> str:
        """Return a pose (4, 4) in words: position [m] and quaternion (x, y, z, w)."""
        return (f'position {np.round(T[:3, 3], 4).tolist()} m, orientation '
                f'{np.round(matrix_quaternion(T[:3, :3]), 4).tolist()}')


def pose_target(model: RobotModel, params_path: Path, q_goal: np.ndarray,
                position=None) -> PoseTarget:
    """Return the pose of the parameters' tool (the last attractive link) at ``q_goal``.

    ``position`` (3,) [m], when given, replaces the pose's position.
    """
    links = PlannerParameters.from_yaml(str(params_path)).attractive_links
    if not links:
        raise SystemExit(f'demo: --pose needs a tool link; {params_path.name} names no '
                         f'attractive_links')
    link = links[-1]
    T = model.link_pose_array(np.asarray(q_goal, float))[model.link_index(link)].copy()
    if position is not None:
        T[:3, 3] = position
    goal = PoseGoal(tuple(T[:3, 3]), tuple(matrix_quaternion(T[:3, :3])), link,
                    DEFAULT_POSITION_TOLERANCE, DEFAULT_ORIENTATION_TOLERANCE)
    return PoseTarget(link, T, goal)


def tool_poses(model: RobotModel, link: str, positions: np.ndarray) -> np.ndarray:
    """Return the link's poses (K, 4, 4) at configurations (K, n)."""
    index = model.link_index(link)
    return np.array([model.link_pose_array(q)[index] for q in positions]).reshape(-1, 4, 4)


class Recording:
    """What the emulated controller commanded, from the first trajectory it took on."""

    def __init__(self, emulator: ControllerEmulator):
        """Read the history of ``emulator``."""
        with emulator.lock:
            controller = emulator.controller
            accepted = [t for t, _ in controller.accepted]
            steps = [s for s in controller.steps if accepted and s.time >= accepted[0] - 0.2]
            self.refusals = list(controller.refusals)
        self.names = list(controller.joints)
        self.t0 = accepted[0] if accepted else 0.0
        self.times = np.array([s.time - self.t0 for s in steps])
        shape = (len(steps), len(self.names))
        self.positions = np.array([s.positions for s in steps]).reshape(shape)
        self.velocities = np.array([s.velocities for s in steps]).reshape(shape)
        self.accepted = [t - self.t0 for t in accepted]


class DemoGraph:
    """This process's side of the graph: robot, obstacles, goal sender, listeners."""

    def __init__(self, context, urdf_text: str, emulator: ControllerEmulator,
                 other_joints: Dict[str, float], obstacles: MarkerArray, srdf_text: str = ''):
        """Create publishers, subscriptions and timers."""
        self.node = rclpy.create_node('demo', context=context)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        n = self.node
        self.emulator = emulator
        self.other_joints = dict(other_joints)
        self.obstacles = obstacles
        self.description = n.create_publisher(String, 'robot_description', latched)
        self.description.publish(String(data=urdf_text))
        if srdf_text:  # as MoveIt's move_group does, beside the URDF
            self.semantic = n.create_publisher(String, 'robot_description_semantic', latched)
            self.semantic.publish(String(data=srdf_text))
        self.joint_states = n.create_publisher(JointState, 'joint_states', 10)
        # Latched, so the node has the obstacles whenever it joins the graph.
        self.obstacle_pub = n.create_publisher(MarkerArray, 'obstacles', latched)
        self.obstacle_pub.publish(obstacles)
        self.goal = n.create_publisher(JointState, f'{NODE}/goal', 10)
        self.pose_goal = n.create_publisher(PoseStamped, f'{NODE}/pose_goal', 10)
        self.cond = threading.Condition()
        self.statuses: List[DiagnosticStatus] = []
        self.trajectories: List[JointTrajectory] = []
        n.create_subscription(DiagnosticStatus, f'{NODE}/status', self._on_status, 10)
        n.create_subscription(JointTrajectory, 'joint_trajectory', self._on_trajectory, 10)
        n.create_subscription(String, f'{emulator.get_name()}/refusals', self._on_refusal, 10)
        if self.other_joints:
            n.create_timer(1.0 / OTHER_STATE_RATE, self._publish_other_state)
        n.create_timer(0.5, lambda: self.obstacle_pub.publish(self.obstacles))
        self.spinning = SpinningThread(context, [n, emulator])

    def _publish_other_state(self) -> None:
        msg = JointState(name=list(self.other_joints), position=list(self.other_joints.values()))
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.joint_states.publish(msg)

    def _on_refusal(self, msg: String) -> None:
        print(f'[demo] the controller refused a trajectory: {msg.data}', flush=True)

    def _on_status(self, msg: DiagnosticStatus) -> None:
        values = conv.status_values(msg)
        if values.get('state') != 'rejected' or values.get('status') not in (
                'no_robot_model', 'no_joint_state'):
            print(f'[demo] status: goal {values.get("goal_id")} {values.get("state")}: '
                  f'{msg.message}', flush=True)
        with self.cond:
            self.statuses.append(msg)
            self.cond.notify_all()

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        if msg.points:
            print(f'[demo] trajectory: {len(msg.points)} points over '
                  f'{conv.duration_to_seconds(msg.points[-1].time_from_start):.2f} s, sent to '
                  f'the controller', flush=True)
        with self.cond:
            self.trajectories.append(msg)
            self.cond.notify_all()

    def wait(self, predicate, deadline: float) -> bool:
        """Wait until ``predicate()`` or the deadline (time.monotonic())."""
        with self.cond:
            return self.cond.wait_for(predicate, max(0.0, deadline - time.monotonic()))

    def executed(self) -> bool:
        """Return True once the controller took a trajectory and finished it."""
        with self.emulator.lock:
            controller = self.emulator.controller
            return bool(controller.accepted) and controller.finished(
                self.emulator.now_seconds())


def run_goal(graph: DemoGraph, send: Callable[[], None], deadline: float
             ) -> Optional[DiagnosticStatus]:
    """Send the goal (``send()``) until the node can take it; returns its final status.

    A send the node answers late may be followed by another, which supersedes it: the final
    status is the newest accepted goal's (a superseded one's 'preempted' is passed over,
    since this demo is the only goal sender). None: no final status before the deadline.
    """
    # The goal must not overtake the obstacles: wait until the node subscribes to them, then
    # give the latched sample a moment to arrive.
    while graph.obstacle_pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        graph.wait(lambda: False, time.monotonic() + 0.05)
    graph.wait(lambda: False, time.monotonic() + 0.5)
    with graph.cond:
        start = len(graph.statuses)

    def accepted():
        return [conv.status_values(s)['goal_id'] for s in graph.statuses[start:]
                if conv.status_values(s).get('state') == 'accepted']

    def final():
        ids = accepted()
        return [s for s in graph.statuses[start:] if ids and conv.status_values(s)['goal_id']
                == ids[-1] and conv.status_values(s)['state'] not in ('accepted', 'planning',
                                                                      'preempted')]
    while time.monotonic() < deadline:
        with graph.cond:
            mark = len(graph.statuses)
        send()

        def answered():
            return [s for s in graph.statuses[mark:] if conv.status_values(s).get('state')
                    not in ('planning',)]
        if not graph.wait(lambda: answered() or accepted(), min(deadline,
                                                                time.monotonic() + 2.0)):
            continue
        with graph.cond:
            taken = bool(accepted())
            refused = None if taken else answered()[0]
        if refused is not None and conv.status_values(refused)['state'] == 'rejected':
            if conv.status_values(refused)['status'] not in ('no_robot_model',
                                                             'no_joint_state'):
                return refused
            graph.wait(lambda: False, time.monotonic() + 0.3)  # The node is still starting.
            continue
        if graph.wait(final, deadline):
            return final()[0]
        return None
    return None


def _turn(o, a, b) -> float:
    """Return the z of (a - o) x (b - o): positive for a left turn."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (K, 2) of 2-D points, counter-clockwise (monotone chain)."""
    pts = sorted(set(map(tuple, np.round(points, 9))))
    if len(pts) < 3:
        return np.array(pts)

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and _turn(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]
    return np.array(half(pts) + half(reversed(pts)))


_BOX_CORNERS = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5)
                         for z in (-0.5, 0.5)])


def _footprint(kind, T, size=(), radius=0.0):
    """Outline (K, 2) in the x-y plane of a box, sphere or cylinder posed by T."""
    if kind == 'box':
        corners = (_BOX_CORNERS * np.asarray(size)) @ T[:3, :3].T + T[:3, 3]
        return _hull(corners[:, :2])
    angles = np.linspace(0, 2 * np.pi, 40)
    return np.c_[T[0, 3] + radius * np.cos(angles), T[1, 3] + radius * np.sin(angles)]


def draw(path: str, robot: str, model: RobotModel, planar: bool, obstacles,
         recording: Recording, goal: np.ndarray, target: Optional[PoseTarget] = None
         ) -> None:
    """Write the motion picture: the arm over time (planar) or joint positions over time.

    With a pose ``target``, ``goal`` is where the plan ended; the picture adds the tool's
    target (planar: its position and x axis; otherwise the tool's position over time).
    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot as plt
    moving = len(recording.times) > 0
    times = recording.times if moving else np.zeros(1)
    q = recording.positions if moving else goal[None]
    goal_words = 'the plan\'s end for the tool\'s target' if target else 'goal'
    if target is not None and not planar:
        fig, (ax, tool_ax) = plt.subplots(2, 1, figsize=(7, 8), sharex=True)
    else:
        fig, ax = plt.subplots(figsize=(7, 6))
    if planar:
        for obstacle in obstacles:
            outline = _footprint(obstacle.kind, obstacle.T_world_obstacle, obstacle.size,
                                 obstacle.radius)
            ax.fill(outline[:, 0], outline[:, 1], color='tab:red', alpha=0.5)
        picks = np.unique(np.linspace(0, len(q) - 1, 9).round().astype(int))
        colors = plt.cm.viridis(np.linspace(0, 1, len(picks)))
        for color, k in zip(colors, picks):
            T = model.link_pose_array(q[k])
            for element in model.collision_elements:
                if element.kind not in ('box', 'sphere', 'cylinder'):
                    continue
                T_e = T[model.link_index(element.link)] @ element.T_link_geometry
                if T_e[2, 3] < -0.1:
                    continue  # Below the plane of motion (a base pedestal).
                outline = _footprint(element.kind, T_e, element.size, element.radius)
                ax.plot(*np.vstack([outline, outline[:1]]).T, color=color, lw=1.2)
        T_goal = model.link_pose_array(goal)
        for element in model.collision_elements:
            T_e = T_goal[model.link_index(element.link)] @ element.T_link_geometry
            if element.kind == 'box' and T_e[2, 3] >= -0.1:
                outline = _footprint('box', T_e, element.size)
                ax.plot(*np.vstack([outline, outline[:1]]).T, 'k--', lw=0.8)
        if target is not None:
            T = target.T_world_link
            ax.plot(T[0, 3], T[1, 3], '*', color='k', ms=14, label=f'{target.link} target')
            ax.arrow(T[0, 3], T[1, 3], 0.15 * T[0, 0], 0.15 * T[1, 0], color='k',
                     width=0.005)
            ax.legend(fontsize=8)
        ax.set_aspect('equal')
        ax.set_xlabel('x [m]')
        ax.set_ylabel('y [m]')
        ax.set_title(f'{robot}: the arm as the emulated controller moved it\n'
                     f'(dark to light over time; dashed: {goal_words}; red: obstacles)')
    else:
        for j, name in enumerate(model.joint_names):
            line, = ax.plot(times, q[:, j], label=name)
            ax.axhline(goal[j], color=line.get_color(), ls=':', lw=0.8)
        ax.set_ylabel('joint position [rad]')
        ax.legend(fontsize=8)
        ax.set_title(f'{robot}: joint positions commanded by the emulated controller\n'
                     f'(dotted: {goal_words})')
        if target is not None:
            p = tool_poses(model, target.link, q)[:, :3, 3]
            for k, axis in enumerate('xyz'):
                line, = tool_ax.plot(times, p[:, k], label=f'{target.link} {axis}')
                tool_ax.axhline(target.T_world_link[k, 3], color=line.get_color(), ls=':',
                                lw=0.8)
            tool_ax.set_ylabel('tool position [m]')
            tool_ax.legend(fontsize=8)
            tool_ax.set_title('the tool\'s position (dotted: its target)')
            tool_ax.set_xlabel('time [s]')
        else:
            ax.set_xlabel('time [s]')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def draw_joints(path: str, robot: str, model: RobotModel, recording: Recording,
                goal: np.ndarray, goal_words: str = 'goal') -> None:
    """Write the joint positions and velocities over time as the controller executed them.

    The dotted lines are ``goal``, named ``goal_words`` in the title.
    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot as plt
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for j, name in enumerate(recording.names):
        line, = top.plot(recording.times, recording.positions[:, j], label=name)
        top.axhline(goal[j], color=line.get_color(), ls=':', lw=0.8)
        bottom.plot(recording.times, recording.velocities[:, j], color=line.get_color())
        limit = model.velocity_limits[j]
        bottom.axhline(limit, color=line.get_color(), ls='--', lw=0.6)
        bottom.axhline(-limit, color=line.get_color(), ls='--', lw=0.6)
    for t in recording.accepted:
        for ax in (top, bottom):
            ax.axvline(t, color='0.5', lw=0.8)
    top.set_ylabel('position [rad]')
    bottom.set_ylabel('velocity [rad/s]')
    bottom.set_xlabel('time since the first accepted trajectory [s]')
    top.legend(fontsize=8, ncol=2)
    top.set_title(f'{robot}: joint states of the emulated joint_trajectory_controller\n'
                  f'(grey: a trajectory accepted; dotted: {goal_words}; dashed: URDF '
                  f'velocity limits; '
                  f'{len(recording.refusals)} refused)')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def wait_executed(graph: DemoGraph, deadline: float) -> np.ndarray:
    """Wait until the controller finished the trajectory; return its final command (n,)."""
    graph.wait(lambda: graph.trajectories, deadline)
    while not graph.executed() and time.monotonic() < deadline:
        graph.wait(lambda: False, time.monotonic() + 0.05)
    with graph.emulator.lock:
        return graph.emulator.controller.command.positions.copy()


def report_pose(graph: DemoGraph, status: DiagnosticStatus, model: RobotModel,
                target: PoseTarget, final: np.ndarray) -> bool:
    """Print the target pose, the reached one and their errors; return True if reached.

    The reached pose is this process's forward kinematics of the controller's final
    command; the node's own figures (its plan's end) are printed beside them.
    """
    values = conv.status_values(status)
    T = tool_poses(model, target.link, final[None])[0]
    position, angle = target.goal.errors(T)
    reached = graph.executed() and target.goal.reached_by(T)
    print(f'[demo] {target.link} target: {target.describe(target.T_world_link)}', flush=True)
    print(f'[demo] {target.link} reached: {target.describe(T)}', flush=True)
    print(f'[demo] pose errors: position {position * 1e3:.3f} mm (tolerance '
          f'{target.goal.position_tolerance * 1e3:.3f} mm), orientation {angle:.5f} rad '
          f'(tolerance {target.goal.orientation_tolerance:.5f} rad); the node reported '
          f'{float(values["goal_position_error"]) * 1e3:.3f} mm and '
          f'{float(values["goal_orientation_error"]):.5f} rad at its plan\'s end', flush=True)
    print(f'[demo] robot {"reached" if reached else "did not reach"} the pose', flush=True)
    return reached


def run(argv=None) -> int:
    """Run the demo; returns the exit code (0: the robot reached the goal)."""
    parser = argparse.ArgumentParser(prog='demo', description=__doc__.splitlines()[0])
    parser.add_argument('--robot', choices=sorted(ROBOTS), default='two_link')
    parser.add_argument('--pose', action='store_true', help='send the goal as a pose of the '
                        'tool on ~/pose_goal instead of joint positions on ~/goal')
    parser.add_argument('--output', help='PNG of the motion (default: demo_<robot>.png, '
                        'demo_<robot>_pose.png with --pose); the joint states go beside it, '
                        'to <output>_joints.png')
    parser.add_argument('--timeout', type=float, default=30.0, help='give up after [s]')
    args = parser.parse_args(argv)
    started = time.monotonic()
    deadline = started + args.timeout
    output = args.output or f'demo_{args.robot}{"_pose" if args.pose else ""}.png'
    joints_output = str(Path(output).with_name(Path(output).stem + '_joints.png'))
    urdf_name, params_name, scene_name, planar = ROBOTS[args.robot]
    config = config_dir()
    package_paths = []
    if urdf_name is None:
        urdf, share = find_panda()
        package_paths.append(str(share))
    else:
        urdf = config / urdf_name
    scene = load_scene(str(config / scene_name))
    model = RobotModel.from_urdf_file(str(urdf), package_paths)
    problem = resolve_problem(scene, model)
    goal = dict(zip(problem.model.joint_names, problem.goal))
    state = {n: v for n, v in problem.model.variable_values(problem.start).items()
             if n not in problem.model.mimic}
    target = pose_target(problem.model, config / params_name, problem.goal,
                         POSE_POSITIONS.get(args.robot)) if args.pose else None

    node_cmd = [sys.executable, '-m', 'workspace_pf_planner.ros.node', '--ros-args',
                '--params-file', str(config / params_name),
                '-p', f'planned_joints:={list(problem.model.joint_names)}',
                '-p', f'package_paths:={package_paths}']
    if args.robot == 'panda':
        node_cmd += ['-p', 'velocity_scaling:=1.0', '-p', 'time_limit:=8.0']
    if target is not None:
        node_cmd += ['-p', f'tool_link:={target.link}',
                     '-p', f'pose_position_tolerance:={target.goal.position_tolerance}',
                     '-p', f'pose_orientation_tolerance:={target.goal.orientation_tolerance}']
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parent.parent)
    env['PYTHONPATH'] = root + (os.pathsep + env['PYTHONPATH'] if env.get('PYTHONPATH')
                                else '')
    print(f'[demo] robot {args.robot}: {len(problem.obstacles)} obstacles, start '
          f'{np.round(problem.start, 3).tolist()}, ' + (
              f'goal: the pose of {target.link}, {target.describe(target.T_world_link)}'
              if target is not None else
              f'goal {np.round(problem.goal, 3).tolist()}'), flush=True)
    node_proc = subprocess.Popen(node_cmd, env=env, start_new_session=True)
    print(f'[demo] planner node started (pid {node_proc.pid}, DDS domain '
          f'{os.environ.get("ROS_DOMAIN_ID", "0")})', flush=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    # The controller moves the planned joints; the others (the Panda's fingers) stand still.
    planned = list(problem.model.joint_names)
    emulator = ControllerEmulator(planned, [state[n] for n in planned], context=context,
                                  parameter_overrides=[Parameter('state_rate',
                                                                 value=STATE_RATE)])
    others = {n: v for n, v in state.items() if n not in planned}
    markers = obstacles_to_marker_array(problem.obstacles, problem.model.root_link,
                                        ns='scene')
    srdf = Path(urdf).parent.parent / 'srdf' / f'{Path(urdf).stem}.srdf'
    graph = DemoGraph(context, Path(urdf).read_text(), emulator, others, markers,
                      srdf.read_text() if urdf_name is None and srdf.is_file() else '')
    if target is not None:
        pose_msg = target.message(problem.model.root_link)

        def send():
            graph.pose_goal.publish(pose_msg)
    else:
        def send():
            graph.goal.publish(JointState(name=list(goal), position=list(goal.values())))
    code = 1
    end = problem.goal
    try:
        status = run_goal(graph, send, deadline)
        if status is None:
            print('[demo] no answer from the planner node in time', flush=True)
        elif conv.status_values(status)['state'] != 'reached':
            print(f'[demo] the goal was not reached: {status.message}', flush=True)
        else:
            values = conv.status_values(status)
            print(f'[demo] planning time {float(values["planning_time"]) * 1e3:.0f} ms, '
                  f'{values["iterations"]} iterations, min clearance '
                  f'{float(values["min_clearance"]):.3f} m', flush=True)
            final = wait_executed(graph, deadline)
            if target is not None:
                end = final
                reached = report_pose(graph, status, problem.model, target, final)
            else:
                error = float(np.linalg.norm(final - problem.goal))
                reached = graph.executed() and error <= 0.01 + 1e-9
                print(f'[demo] robot {"reached" if reached else "did not reach"} the goal: '
                      f'final error {error:.5f} rad', flush=True)
            print(f'[demo] done after {time.monotonic() - started:.1f} s', flush=True)
            code = 0 if reached else 1
        recording = Recording(emulator)
        print(f'[demo] the controller accepted {len(recording.accepted)} and refused '
              f'{len(recording.refusals)} trajectories', flush=True)
        draw(output, args.robot, problem.model, planar, problem.obstacles, recording, end,
             target)
        print(f'[demo] wrote {output}', flush=True)
        if len(recording.times):
            draw_joints(joints_output, args.robot, problem.model, recording, end,
                        'the plan\'s end' if target is not None else 'goal')
            print(f'[demo] wrote {joints_output}', flush=True)
    finally:
        graph.spinning.stop()
        graph.node.destroy_node()
        emulator.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_process(node_proc, timeout=5.0)
    return code


def main(argv=None) -> None:
    """Console-script entry point."""
    sys.exit(run(argv))


if __name__ == '__main__':
    main()
