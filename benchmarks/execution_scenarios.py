# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Drop a box onto a Panda's executing motion; print what the emulated controller did.

    python benchmarks/execution_scenarios.py [--runs 20] [--scenarios path,goal] [--seed 0]
        [--problems 10] [--domain-id 18] [--json out.json]

Each run starts the planner node (config/panda.yaml) and the JTC emulator
(``emulator.jtc_node``) as processes of their own, on a problem of
benchmarks/generate_problems.py, and sends the goal. Once the emulator accepted the goal's
trajectory, when the arm's joint states show it has come a seeded share (10-60 %; earlier
when a later moment leaves no room, never before a box can be chosen) of the motion's
duration along it, a 6-10 cm box is published on ``obstacles``: ``path`` puts it at
the tool or the elbow where they will be later along the motion, ``goal`` at the tool at the
goal. The box comes down where the arm can still stop short of it: it keeps 3 cm (convex hulls
of the link meshes) from everything the arm passes, from where its joint states put it at the
drop, over the node's reaction time (0.5 s) and the stop from there within the acceleration
and jerk limits of config/panda.yaml (``execution.braking.path_stop``, as the node brakes);
``path`` keeps clear of the goal configuration too. It touches the exact meshes where it is
put. A box within that reach cannot be avoided by a controller that brakes along its path.
Per run and per scenario it prints: goal reached at rest (joint_states within 0.01 rad of the
goal, every speed below 0.01 rad/s), trajectories refused by the emulator and why, command
jumps (a joint_states step beyond the URDF velocity limit x time step x 1.1 + 1e-4), states in
contact with the obstacles present then (exact meshes), the time from the box's publication
to the next accepted trajectory, and the statuses said after the drop. A good node reaches
the goal at rest in ``path`` runs and comes to rest short of the box in ``goal`` runs, with
no refusal, jump or contact.
"""

import argparse
from collections import Counter
import json
import os
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from diagnostic_msgs.msg import DiagnosticStatus
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

REPO_ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO_ROOT))
sys.path.insert(0, str(REPO_ROOT / 'benchmarks'))

import generate_problems  # noqa: E402
from workspace_pf_planner.ros import conversions as conv  # noqa: E402
from workspace_pf_planner.ros.spinning import SpinningThread  # noqa: E402
from workspace_pf_planner.ros.visualization import (  # noqa: E402
    obstacle_to_marker, obstacles_to_marker_array)
from workspace_pf_planner.emulator.jtc_node import trajectory_from_msg  # noqa: E402
from workspace_pf_planner.emulator.jtc_rules import EmulatedController  # noqa: E402
from workspace_pf_planner.collision.robot_geometry import RobotGeometry  # noqa: E402
from workspace_pf_planner.collision.shapes import Obstacle  # noqa: E402
from workspace_pf_planner.collision.world import CollisionWorld  # noqa: E402
from workspace_pf_planner.execution.braking import path_stop  # noqa: E402
from workspace_pf_planner.execution.commanded import CommandedMotion  # noqa: E402
from workspace_pf_planner.execution.interpolation import (  # noqa: E402
    KinematicState, sample_knots)
from workspace_pf_planner.execution.limits import joint_limits  # noqa: E402
from workspace_pf_planner.supervisor.execution import controller_start  # noqa: E402
from workspace_pf_planner.params import PlannerParameters  # noqa: E402
from workspace_pf_planner.model.transforms import pose_matrix  # noqa: E402
from workspace_pf_planner.processes import stop_process  # noqa: E402
from workspace_pf_planner.model.robot_model import RobotModel  # noqa: E402
from workspace_pf_planner.scene import load_scene, resolve_problem  # noqa: E402
from workspace_pf_planner.supervisor.descriptions import parse_semantic  # noqa: E402

NODE = 'workspace_pf_planner'
EMULATOR = 'jtc_emulator'
PANDA_URDF = Path(generate_problems.ROBOTS_DIR, 'panda_description', 'urdf', 'panda.urdf')
FRAME = 'panda_link0'
HELD = {'panda_finger_joint1': 0.04}
# Emulator cycles and joint_states [Hz]: the low end of what the emulator allows, so that
# this process keeps up on a loaded machine.
STATE_RATE = 100.0
DROP_FRACTION = (0.1, 0.6)  # moment of the drop, share of the motion's duration
BOX_SIZE = (0.06, 0.10)  # edge of the dropped cube [m]
PADDING = 0.03  # distance the box keeps from the arm at the drop and at the goal [m]
REACTION = 0.5  # time from the drop to an accepted stop that the box leaves the node [s]
ROOM = 0.6  # path beyond the arm's reach, at least, where a box may come down [s]
LEAD = 0.2  # span of progress after the chosen moment within which a box may drop [s]
PLACEMENTS = 6  # tries to place a box ahead of the arm at a drop
LINKS = ('panda_hand_tcp', 'panda_link4')  # the tool and the elbow
GOAL_TOLERANCE = 0.01  # [rad]
REST_SPEED = 0.01  # [rad/s]
QUIET = 3.0  # no status, acceptance nor motion for this long after the drop ends a run [s]
CAUGHT_UP = 0.5  # newest joint state's age below which this process keeps up [s]
START_TIMEOUT = 120.0  # the first start compiles the kernels [s]
WORKING = ('accepted', 'planning')  # statuses before a goal's answer
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
# What each topic's message is kept as.
CONVERT = {
    'states': lambda m: (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9,
                         np.array(m.position), np.array(m.velocity)),
    'accepted': lambda m: json.loads(m.data),
    'refusals': lambda m: m.data,
    'statuses': lambda m: (time.time(), conv.status_values(m).get('state'),
                           conv.status_values(m).get('status'), m.message),
    'trajectories': lambda m: m,
}


class Graph:
    """This process's side: goal, obstacles and finger states out; what happens, in."""

    def __init__(self, context, joints):
        """Create the node, its topics, and spin it in a thread."""
        self.node = rclpy.create_node('execution_scenarios', context=context)
        n, self.joints = self.node, list(joints)
        self.goal_pub = n.create_publisher(JointState, f'{NODE}/goal', 10)
        self.obstacle_pub = n.create_publisher(MarkerArray, 'obstacles', 10)
        self.finger_pub = n.create_publisher(JointState, 'joint_states', 10)
        self.cond = threading.Condition()
        self.placing = 0.4  # what choosing a box took last [s]
        self.reset()
        for kind, topic, key in ((JointState, 'joint_states', 'states'),
                                 (String, f'{EMULATOR}/accepted', 'accepted'),
                                 (String, f'{EMULATOR}/refusals', 'refusals'),
                                 (DiagnosticStatus, f'{NODE}/status', 'statuses'),
                                 (JointTrajectory, 'joint_trajectory', 'trajectories')):
            n.create_subscription(kind, topic, lambda m, k=key: self._record(k, m), RELIABLE)
        n.create_timer(0.1, lambda: self.finger_pub.publish(
            JointState(name=list(HELD), position=list(HELD.values()))))
        self.spinning = SpinningThread(context, [n])

    def reset(self):
        """Forget what the previous run received; ignore its processes' late states."""
        with self.cond:
            self.started = time.time()
            self.log = {k: [] for k in ('states', 'accepted', 'refusals', 'statuses',
                                        'trajectories')}

    def _record(self, key, msg):
        if key == 'states' and list(msg.name) != self.joints:
            return  # our own finger states
        if key == 'trajectories' and not msg.points:
            return  # an empty stop
        entry = CONVERT[key](msg)
        with self.cond:
            if key == 'states' and entry[0] < self.started:
                return  # the previous run's emulator, delivered late
            self.log[key].append(entry)
            self.cond.notify_all()

    def wait(self, predicate, timeout):
        """Wait until ``predicate()`` holds (under the lock); return whether it did."""
        with self.cond:
            return self.cond.wait_for(predicate, timeout)

    def close(self):
        """Stop spinning and destroy the node."""
        self.spinning.stop()
        self.node.destroy_node()


def start_processes(urdf, share, start, log_dir, tag):
    """Start the emulator (holding ``start``) and the planner node; return both."""
    env = dict(os.environ)
    env['PYTHONPATH'] = str(REPO_ROOT) + os.pathsep + env.get('PYTHONPATH', '')
    srdf = urdf.parent.parent / 'srdf' / 'panda.srdf'
    commands = {
        'emulator': ['workspace_pf_planner.emulator.jtc_node', '--ros-args', '-p',
                     f'joints:={[f"panda_joint{i}" for i in range(1, 8)]}', '-p',
                     f'initial_positions:={[float(x) for x in start]}',
                     '-p', f'state_rate:={STATE_RATE}'],
        'node': ['workspace_pf_planner.ros.node', '--ros-args', '--params-file',
                 str(REPO_ROOT / 'config' / 'panda.yaml'), '-p', f'urdf_path:={urdf}',
                 '-p', f'srdf_path:={srdf}', '-p', f'package_paths:=[{share}]']}
    processes = []
    for name, args in commands.items():
        with open(Path(log_dir) / f'{tag}_{name}.log', 'w') as log:
            processes.append(subprocess.Popen([sys.executable, '-m'] + args, env=env,
                                              stdout=log, stderr=subprocess.STDOUT,
                                              start_new_session=True))
    return processes


def send_goal(graph, goal, timeout):
    """Send the goal until the node takes it; return True once its trajectory is accepted."""
    deadline = time.monotonic() + timeout
    graph.wait(lambda: graph.goal_pub.get_subscription_count() > 0 and
               graph.obstacle_pub.get_subscription_count() > 0, timeout)
    while time.monotonic() < deadline:
        with graph.cond:
            mark = len(graph.log['statuses'])
        graph.goal_pub.publish(JointState(name=graph.joints, position=list(goal)))
        if not graph.wait(lambda: len(graph.log['statuses']) > mark, 5.0):
            continue

        def answers():
            return [s for s in graph.log['statuses'][mark:] if s[1] not in WORKING]
        # The first plan may wait for the kernels to compile: no resending meanwhile. The
        # arm moves once the emulator took the trajectory, before the node says 'reached'.
        graph.wait(lambda: answers() or graph.log['accepted'], deadline - time.monotonic())
        if graph.log['accepted']:
            return True
        if answers() and answers()[0][1] == 'rejected':
            time.sleep(0.3)  # the node is still starting (no model or arm state yet)
            continue
        return graph.wait(lambda: graph.log['accepted'], 5.0)
    return False


def box(name, centre, edge):
    """Return an axis-aligned cube obstacle."""
    return Obstacle(name, 'box', pose_matrix(centre, (0.0, 0.0, 0.0, 1.0)), size=(edge,) * 3)


def touches(geometry, obstacle, configurations, padding=0.0):
    """Return True when any configuration comes within ``padding`` of the obstacle.

    Exact meshes without a padding, else their convex hulls (which contain them).
    """
    world = CollisionWorld(geometry, [obstacle])
    return world.first_collision(np.asarray(configurations), padding == 0.0, padding) >= 0


def predicted_motion(msg, joints, start):
    """Return (times [s], positions, velocities, commanded) of a trajectory executed from rest.

    The emulator's own rules, offline: the motion between sparse points is the controller's
    spline, not the straight line between them. ``commanded`` is the CommandedMotion the
    node keeps of it, on the same clock as ``times``.
    """
    trajectory = trajectory_from_msg(msg)
    period = 1.0 / STATE_RATE
    controller = EmulatedController(tuple(joints), np.asarray(start, float), period)
    controller.receive(trajectory, trajectory.stamp)
    end = conv.duration_to_seconds(msg.points[-1].time_from_start) + 2 * period
    times = np.arange(0.0, end, period)
    controller.update(trajectory.stamp)  # takes the message: its knots start at this state
    # Every later cycle at once (it runs while the arm moves): each cycle commands the
    # sample one period ahead, as ``update`` does.
    q, v, _ = sample_knots(controller._active.knots, trajectory.stamp + times + period)
    commanded = CommandedMotion(conv.msg_to_trajectory(msg), KinematicState.at_rest(start),
                                -period)
    return times, q, v, commanded


def along(times, positions, moments):
    """Return the configurations at ``moments`` [s] of a sampled motion."""
    return [np.array([np.interp(t, times, positions[:, j]) for j in range(positions.shape[1])])
            for t in moments]


def reach(motion, moment, limits, since=None):
    """Return what the arm may pass for a box dropped from ``since`` to ``moment`` [s].

    For a drop at any moment between ``since`` (default ``moment``) and ``moment``: the
    configurations over the node's reaction time after it, then the stop from there within
    ``limits`` as the node brakes (on the motion's path, ``path_stop``). Returns the
    configurations and the latest time the arm would be at rest.
    """
    times, positions, _, commanded = motion
    since = moment if since is None else since
    end = float(times[-1])
    passed = [along(times, positions, np.linspace(
        since, min(moment + REACTION, end), 26 + int(50 * (moment - since))))]
    rest = 0.0
    for react in np.linspace(since, moment, 1 + int(np.ceil((moment - since) / 0.1))):
        react = min(react + REACTION, end)
        state = controller_start(commanded, commanded.trajectory.positions[-1], react)
        stop = path_stop(commanded, state, react, limits)
        passed.append(CommandedMotion(stop.trajectory, state, 0.0).samples_from(0.0, 0.03))
        rest = max(rest, react + stop.time)
    return np.vstack(passed), rest


def place_box(rng, scenario, geometry, motion, goal, moment, limits, since=None):
    """Return (box, where) for a drop at ``moment`` [s] along the motion, or None.

    The box touches the arm's exact meshes at a later configuration of the motion (``goal``:
    at the goal) and keeps PADDING from all the arm passes (``reach``) before it can be at
    rest.
    """
    model, duration = geometry.model, float(motion[0][-1])
    passed, rest = reach(motion, moment, limits, since)
    if rest + 0.05 >= duration:
        return None  # no path left beyond the stop
    # The tool's and the elbow's origins where the arm passes: a box around one of them
    # (padded) touches the arm there, found without the costlier hull distances.
    origins = np.array([[model.point_position(q, link, (0.0, 0.0, 0.0)) for link in LINKS]
                        for q in passed]).reshape(-1, 3)
    for _ in range(4):
        edge = rng.uniform(*BOX_SIZE)
        if scenario == 'goal':
            candidates = [(duration, LINKS[0])]
        else:
            later = rng.uniform(rest + 0.05, duration, 20)
            candidates = [(t, LINKS[rng.integers(len(LINKS))]) for t in later]
        for t, link in candidates:
            q = goal if scenario == 'goal' else along(motion[0], motion[1], [t])[0]
            centre = model.point_position(q, link, (0.0, 0.0, 0.0))
            if np.min(np.max(np.abs(origins - centre), axis=1)) <= edge / 2 + PADDING:
                continue
            obstacle = box('drop', centre, edge)
            if not touches(geometry, obstacle, [q]) or touches(geometry, obstacle, passed,
                                                               PADDING):
                continue
            if scenario == 'path' and touches(geometry, obstacle, [goal], PADDING):
                continue
            return obstacle, f'{link} at {t:.2f} s'
    return None


def choose_drop(rng, scenario, geometry, motion, goal, limits, earliest):
    """Return (drop moment along the motion [s], placed box, placing time [s]), or None.

    The box fits a drop anywhere in the LEAD after the moment. Tried from ``earliest()``
    [s] on (the arm moves while a box is chosen), later moments first, earlier ones after a
    miss (they leave more path beyond the arm's reach).
    """
    duration = float(motion[0][-1])
    low, high = DROP_FRACTION[0] * duration, DROP_FRACTION[1] * duration
    for _ in range(8):
        start = earliest()
        drop = rng.uniform(max(low, start), max(high, start))
        if reach(motion, drop + LEAD, limits)[1] + ROOM >= duration:
            high = drop
            continue
        began = time.monotonic()
        placed = place_box(rng, scenario, geometry, motion, goal, drop + LEAD, limits, drop)
        if placed is not None:
            return drop, placed, time.monotonic() - began
        high = drop
    return None


def progress(graph, motion, since):
    """Return how far along the motion [s] the newest joint state puts the arm, or None.

    The nearest configuration of the motion from ``since`` [s] on, plus the state's age.
    """
    times, positions = motion[:2]
    with graph.cond:
        if not graph.log['states']:
            return None
        stamp, q, _ = graph.log['states'][-1]
    ahead = times >= since - 1e-9
    k = int(np.argmin(np.linalg.norm(positions[ahead] - q, axis=1)))
    return float(times[ahead][k]) + max(0.0, time.time() - stamp)


def wait_for_progress(graph, motion, target, timeout):
    """Wait until the joint states put the arm ``target`` [s] along the motion; return it."""
    deadline, reached = time.monotonic() + timeout, 0.0
    while time.monotonic() < deadline:
        now = progress(graph, motion, reached)
        if now is not None:
            reached = max(reached, now)
            if reached >= target:
                return reached
        time.sleep(0.005)
    return None


def jumps(states, limits):
    """Return the command steps beyond the velocity limits: (time, joint, step [rad]).

    A state reports the command of the cycle before, so a step may span the time step
    before it as well as its own: the longer of the two bounds it.
    """
    found = []
    t = np.array([s[0] for s in states])
    q = np.array([s[1] for s in states])
    dt = np.diff(t)
    allowed = np.maximum(dt, np.concatenate(([dt[0]], dt[:-1])))[:, None] * limits
    over = np.abs(np.diff(q, axis=0)) > allowed * 1.1 + 1e-4
    for k, j in zip(*np.nonzero(over)):
        found.append((float(t[k + 1]), int(j), float(abs(q[k + 1, j] - q[k, j]))))
    return found


def contacts(states, geometry, scene, dropped, drop_time):
    """Return (stamp, what) of states touching the obstacles present then (exact meshes).

    ``what`` is ``self`` (a link touches another), ``box`` (the dropped box) or ``scene``.
    """
    before, after = CollisionWorld(geometry, scene), CollisionWorld(geometry, scene + [dropped])
    alone, boxed = CollisionWorld(geometry, []), CollisionWorld(geometry, [dropped])
    found = []
    for t, q, _ in states:
        if (after if t >= drop_time else before).in_collision(q, exact=True):
            what = 'self' if alone.in_collision(q) else (
                'box' if t >= drop_time and boxed.in_collision(q) else 'scene')
            found.append((t, what))
    return found


def settle(graph, drop_time, timeout):
    """Wait until the arm rests and nothing is said or accepted for QUIET seconds.

    Judged on states no older than CAUGHT_UP: on a loaded machine this process may take
    them late, and a backlog must not pass for rest.
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        time.sleep(0.2)
        now = time.time()
        with graph.cond:
            states, log = graph.log['states'], graph.log
            if not states or now - states[-1][0] > CAUGHT_UP:
                continue
            moving = [t for t, _, v in states[-int(STATE_RATE * QUIET) - 1:]
                      if np.abs(v).max() >= REST_SPEED]
            last = max([drop_time] + moving[-1:] + [s[0] for s in log['statuses']]
                       + [a['time'] for a in log['accepted']])
        if now - last >= QUIET:
            return True
    return False


def run_once(graph, scenario, problem, geometry, limits, rng, paths, tag):
    """Run one scenario on one problem; return its record."""
    urdf, share, log_dir = paths
    start, goal, scene = problem['start'], problem['goal'], problem['obstacles']
    graph.reset()
    processes = start_processes(urdf, share, start, log_dir, tag)
    record = {'scenario': scenario, 'problem': problem['name']}
    try:
        graph.wait(lambda: graph.log['states'], START_TIMEOUT)
        graph.wait(lambda: graph.obstacle_pub.get_subscription_count() > 0, START_TIMEOUT)
        graph.obstacle_pub.publish(obstacles_to_marker_array(scene, FRAME, 'scene'))
        time.sleep(0.5)
        if not send_goal(graph, goal, START_TIMEOUT):
            with graph.cond:
                record['skipped'] = 'no trajectory accepted: ' + ', '.join(
                    f'{s[1]}/{s[2]}' for s in graph.log['statuses'])
            return record
        graph.wait(lambda: graph.log['trajectories'], 5.0)
        with graph.cond:
            msg = graph.log['trajectories'][0]
        motion = predicted_motion(msg, graph.joints, start)
        times = motion[0]
        # From when a box can be chosen before the arm gets there (what a placement took).
        chosen = choose_drop(rng, scenario, geometry, motion, goal, limits, lambda: (
            progress(graph, motion, 0.0) or 0.0) + 1.2 * graph.placing)
        if chosen is None:
            record['skipped'] = 'no box placement'
            return record
        # The box was chosen for a drop anywhere in the LEAD after that moment; at the drop
        # the joint states say where the arm is, and a box is placed again, further along,
        # when they put it beyond: a loaded machine makes the drop come later, never closer
        # to the arm than its reach.
        drop, placed, placing = chosen
        graph.placing = placing
        valid_until = drop + LEAD
        wait_for_progress(graph, motion, drop, float(times[-1]) + START_TIMEOUT)
        for _ in range(PLACEMENTS):
            now = progress(graph, motion, drop)
            if placed is not None and now <= valid_until:
                break
            # Ahead of the arm by what a placement took (one that finds no box takes longest).
            began, ahead = time.monotonic(), now + (1.5 * placing if placed else 0.2)
            placed = place_box(rng, scenario, geometry, motion, goal, ahead + LEAD, limits,
                               now)
            placing, valid_until = time.monotonic() - began, ahead + LEAD
        else:
            placed = None
        if placed is None:
            record['skipped'] = 'no room to stop short of a box left at the drop'
            return record
        dropped, where = placed
        markers = obstacles_to_marker_array(scene, FRAME, 'scene')
        markers.markers.append(obstacle_to_marker(dropped, 0, FRAME, 'drop'))
        drop_time = time.time()
        graph.obstacle_pub.publish(markers)
        record['drop_late'] = round(progress(graph, motion, drop) - drop, 3)
        record['settled'] = settle(graph, drop_time, float(times[-1]) + 30.0)
        record.update(measure(graph, geometry, scene, dropped, drop_time, goal))
        record.update(drop_fraction=round(drop / float(times[-1]), 3), box=where,
                      box_edge=round(dropped.size[0], 3), duration=round(float(times[-1]), 3))
        return record
    finally:
        for process in reversed(processes):
            stop_process(process, timeout=5.0)


def measure(graph, geometry, scene, dropped, drop_time, goal):
    """Return the run's figures from what the graph received."""
    with graph.cond:
        log = {k: list(v) for k, v in graph.log.items()}
    states = log['states']
    t, q, v = states[-1]
    names = geometry.model.joint_names
    later = [a['time'] - drop_time for a in log['accepted'] if a['time'] >= drop_time]
    found = jumps(states, geometry.model.velocity_limits)
    touching = contacts(states, geometry, scene, dropped, drop_time)
    at_rest = bool(np.abs(v).max() < REST_SPEED)
    return {
        'reached_at_rest': bool(at_rest and np.linalg.norm(q - goal) <= GOAL_TOLERANCE),
        'at_rest_clear': bool(at_rest and not (touching and touching[-1][0] == t)),
        'final_error': round(float(np.linalg.norm(q - goal)), 4),
        'refusals': log['refusals'],
        'jumps': len(found),
        'jumps_before_drop': sum(s[0] < drop_time for s in found),
        'largest_jump': max(((s, names[j]) for _, j, s in found), default=None),
        'contact_states': len(touching),
        'contact_with': dict(Counter(what for _, what in touching)),
        'first_contact': round(touching[0][0] - drop_time, 3) if touching else None,
        'states': len(states),
        'drop_to_accepted': round(later[0], 4) if later else None,
        'statuses': [f'{s[1]}/{s[2]}' for s in log['statuses'] if s[0] >= drop_time],
    }


def reason_kind(reason):
    """Return a refusal reason with its numbers blanked, to count alike reasons together."""
    return re.sub(r'-?\d+(\.\d+)?', '#', reason)


def summary(records):
    """Return the totals of one scenario's runs."""
    done = [r for r in records if 'skipped' not in r]
    latencies = [r['drop_to_accepted'] for r in done if r['drop_to_accepted'] is not None]
    contact_with = sum((Counter(r['contact_with']) for r in done), Counter())
    total = {k: sum(r[k] for r in done) for k in ('reached_at_rest', 'at_rest_clear', 'jumps',
                                                  'jumps_before_drop', 'contact_states')}
    return dict(
        total, runs=len(records), measured=len(done),
        skipped=Counter(r['skipped'] for r in records if 'skipped' in r),
        not_settled=sum(not r['settled'] for r in done),
        refusals=sum(len(r['refusals']) for r in done),
        refusal_reasons=Counter(reason_kind(x) for r in done for x in r['refusals']),
        runs_with_jumps=sum(r['jumps'] > 0 for r in done),
        largest_jump=max((r['largest_jump'] for r in done if r['largest_jump']), default=None),
        runs_with_contact=sum(r['contact_states'] > 0 for r in done),
        contact_with=contact_with,
        drop_to_accepted_median=float(np.median(latencies)) if latencies else None,
        drop_to_accepted_p95=float(np.percentile(latencies, 95)) if latencies else None,
        runs_without_accepted=len(done) - len(latencies),
        final_statuses=Counter(r['statuses'][-1] if r['statuses'] else '-' for r in done))


def _ms(seconds):
    return 'none' if seconds is None else f'{seconds * 1e3:.0f} ms'


def print_run(index, r):
    """Print one run's line."""
    head = f'{r["scenario"]} {index:2d} {r["problem"]}'
    if 'skipped' in r:
        print(f'{head}: skipped ({r["skipped"]})', flush=True)
        return
    jump = f' (largest {r["largest_jump"][0]:.3f} rad {r["largest_jump"][1]})' \
        if r['largest_jump'] else ''
    contact = '' if r['first_contact'] is None else \
        f' {r["contact_with"]} from +{r["first_contact"]:.2f} s'
    print(f'{head} drop {r["drop_fraction"]:.2f} (+{r["drop_late"] * 1e3:.0f} ms) box '
          f'{r["box_edge"]:.2f} m {r["box"]}: '
          f'at rest at goal {r["reached_at_rest"]} (error {r["final_error"]:.3f}), at rest '
          f'clear {r["at_rest_clear"]}{"" if r["settled"] else ", not at rest in time"} | '
          f'refused {len(r["refusals"])} {sorted(set(map(reason_kind, r["refusals"])))} | '
          f'jumps {r["jumps"]}{jump} | contact states {r["contact_states"]}/{r["states"]}'
          f'{contact} | '
          f'drop->accepted {_ms(r["drop_to_accepted"])} | {" ".join(r["statuses"])}',
          flush=True)


def print_summary(scenario, s):
    """Print one scenario's totals."""
    print(f'== {scenario}: {s["measured"]} measured of {s["runs"]} runs (skipped '
          f'{dict(s["skipped"])}; not at rest in time {s["not_settled"]})\n'
          f'   goal reached at rest: {s["reached_at_rest"]}/{s["measured"]}; at rest clear of '
          f'the obstacles: {s["at_rest_clear"]}/{s["measured"]}\n'
          f'   refused: {s["refusals"]} {dict(s["refusal_reasons"])}\n'
          f'   command jumps: {s["jumps"]} in {s["runs_with_jumps"]} runs '
          f'({s["jumps_before_drop"]} before a drop), largest {s["largest_jump"]}\n'
          f'   states in contact: {s["contact_states"]} in {s["runs_with_contact"]} runs '
          f'{dict(s["contact_with"])}\n'
          f'   drop -> accepted trajectory: median {_ms(s["drop_to_accepted_median"])}, p95 '
          f'{_ms(s["drop_to_accepted_p95"])}, none in {s["runs_without_accepted"]} runs\n'
          f'   last status after the drop: {dict(s["final_statuses"])}', flush=True)


def load_problems(count, seed, out):
    """Return ``count`` generated Panda problems (generated once into ``out``)."""
    index = Path(out) / 'index.json'
    if not index.is_file() or len(json.loads(index.read_text())['panda_generated']) < count:
        generate_problems.generate('panda', count, seed, str(out))
    names = json.loads(index.read_text())['panda_generated'][:count]
    model = RobotModel.from_urdf_file(str(PANDA_URDF), [generate_problems.SHARE])
    problems = []
    for name in names:
        problem = resolve_problem(load_scene(str(Path(out) / name)), model)
        problems.append({'name': name, 'start': problem.start, 'goal': problem.goal,
                         'obstacles': list(problem.obstacles), 'model': problem.model})
    return problems


def main(argv=None):
    """Command line entry; returns an exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--runs', type=int, default=20, help='runs of each scenario')
    parser.add_argument('--scenarios', default='path,goal')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--problems', type=int, default=10, help='problems to cycle through')
    parser.add_argument('--domain-id', type=int, help='ROS_DOMAIN_ID (default: inherited)')
    parser.add_argument('--json', help='write the runs and totals to this file')
    args = parser.parse_args(argv)
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain_id)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    out = REPO_ROOT / 'benchmarks' / 'out' / f'execution_problems_{args.seed}'
    problems = load_problems(args.problems, args.seed, out)
    # The SRDF's disabled pairs, as the node is given them: a self-contact is one it checks.
    pairs, _ = parse_semantic((PANDA_URDF.parent.parent / 'srdf' / 'panda.srdf').read_text())
    geometry = RobotGeometry(problems[0]['model'], sorted(pairs))
    # The limits the node brakes within: where a box leaves it room to stop.
    limits = joint_limits(geometry.model, PlannerParameters.from_yaml(
        str(REPO_ROOT / 'config' / 'panda.yaml')))
    log_dir = tempfile.mkdtemp(prefix='execution_scenarios_')
    print(f'node and emulator logs in {log_dir}', flush=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    graph = Graph(context, problems[0]['model'].joint_names)
    results = {}
    try:
        for scenario in args.scenarios.split(','):
            records = []
            for i in range(args.runs):
                problem = problems[i % len(problems)]
                rng = np.random.default_rng([args.seed, len(results), i])
                records.append(run_once(graph, scenario, problem, geometry, limits, rng,
                                        (PANDA_URDF, generate_problems.SHARE, log_dir),
                                        f'{scenario}{i:02d}'))
                print_run(i, records[-1])
            results[scenario] = {'runs': records, 'summary': summary(records)}
        for scenario, result in results.items():
            print_summary(scenario, result['summary'])
    finally:
        graph.close()
        rclpy.try_shutdown(context=context)
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as stream:
            json.dump(results, stream, indent=1, default=str)
    return 0


if __name__ == '__main__':
    sys.exit(main())
