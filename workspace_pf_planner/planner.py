# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Workspace potential-field planning: τ = Σ Jᵀ F, descent, escapes, verified paths.

The descent is the textbook method (MATH.md): attractive control points pulled to their
positions at the goal, floating repulsive points pushed from obstacles, every force mapped to
joint space by its point's Jacobian transpose and summed there. What is added, each switchable
by a parameter, is what the textbook leaves open:

- a metric step: τ preconditioned by M = Σ ζ_i J_iᵀ J_i + λ I, so that joints with short lever
  arms (the wrist) move as usefully as the shoulder, and a full Gauss-Newton step near the goal;
- joint limits kept by projection, self-collision repelled and checked;
- obstacles whose influence reaches the robot at its goal get a smaller ρ0 and η;
- a joint-space pull toward the goal configuration (frame origins alone do not pin down a
  redundant arm);
- stalls (and creep) detected over a window; escapes by random walks, then a bidirectional
  tree whose extensions are straight moves and descents from both ends;
- every returned path shortcut, then checked against the exact link meshes configuration by
  configuration and along every segment by conservative advancement, and timed.
"""

from dataclasses import dataclass, field
import math
import time
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import kernels
from .geometry import away, CollisionWorld, Obstacle, pose_matrix, RobotGeometry
from .params import PlannerParameters
from .robot_model import RobotModel
from .trajectory import segment_duration, shortcut_path, time_parameterize, Trajectory

REACHED = 'reached'
LOCAL_MINIMUM = 'local_minimum'
MAX_ITERATIONS = 'max_iterations'
TIMEOUT = 'timeout'
START_IN_COLLISION = 'start_in_collision'
GOAL_IN_COLLISION = 'goal_in_collision'
START_OUT_OF_LIMITS = 'start_out_of_limits'
GOAL_OUT_OF_LIMITS = 'goal_out_of_limits'
INVALID_INPUT = 'invalid_input'
PREEMPTED = 'preempted'

# Floor of ρ for the repulsive force [m]: contact must not divide by zero.
_MIN_DISTANCE = 1e-4
# No extra repulsive rows (see PotentialField.evaluate).
_NO_ROWS = kernels.RepulsiveRows(np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0),
                                 np.zeros((0, 3)), np.zeros(0), np.zeros(0))
# Steps of one call of the compiled descent (kernels.descend) between the budget's checks:
# ~2-4 ms.
_DESCENT_CHUNK = 100
# Resolution of the motion checks of the search (descent connects, walks, tree edges,
# shortcuts) [m]: coarse and fast; every returned path is then checked rigorously at
# collision_resolution. MotionBenchMaker: 2 cm 104/105, median 314 ms; 3 cm 104/105,
# 271 ms; 4 cm 103/105, 311 ms (pf-only runs).
_SEARCH_RESOLUTION = 0.03
# Verified motions must keep at least this clearance [m]; closer cannot be told from contact.
_MIN_VERIFIED_CLEARANCE = 1e-4
# The rigorous check first bounds the distances at configurations this far apart in
# robot-point motion [m], all in one batch; conservative advancement one step at a time is
# left for the stretches those bounds do not cover.
_CERTIFY_SPACING = 0.02
# Escape layer: random walks before the tree; the tree's straight-extension length as a
# fraction of the joint ranges' RMS; a descent extension every so many rounds, and its length.
_RANDOM_WALKS = 1
_TWO_WAY_DESCENTS = True
_TREE_STEP = 0.1
_DESCENT_EVERY = 10
_TREE_DESCENT_ITERATIONS = 60
# Step of the tool's straight retreat from a tree's root [m].
_RETREAT_STEP = 0.01
# The lift out of a blocked goal (_lift): null-space motion per 1 cm step [rad], the
# influence distance of its repulsion [m], the iterations of the descent from its end, and
# the tree round that runs it. Lifting before the first round cost the generated UR5
# problems (whose roots' retreats are short) 1.0 -> 1.6-1.8 s in the median for long
# detour paths; from round 30: 0.94 s, and the MotionBenchMaker cage misses still solved
# (cage 14/15 either way, at 1.0-1.5 s instead of 0.8-1.3 s).
_LIFT_NULL_STEP = 0.03
_LIFT_INFLUENCE = 0.1
_LIFT_DESCENT_ITERATIONS = 300
_LIFT_ROUND = 30


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one plan, in the words of SCENE_FORMAT.md."""

    status: str
    message: str
    joint_names: Tuple[str, ...]
    path: np.ndarray  # (N, n) configurations from start to end
    iterations: int = 0
    planning_time: float = 0.0  # [s]
    min_clearance: float = float('nan')  # [m]
    trajectory: Optional[Trajectory] = None
    path_length: float = 0.0  # joint space [rad]
    stats: Dict[str, float] = field(default_factory=dict)

    @property
    def reached(self) -> bool:
        """True when the path ends at the goal."""
        return self.status == REACHED


@dataclass(frozen=True)
class ControlPoints:
    """Control points on the robot: link indices, points in link frames and gains."""

    links: np.ndarray  # (P,) int
    points: np.ndarray  # (P, 3) [m], in the link frames
    gains: np.ndarray  # (P,)

    def positions(self, T_links: np.ndarray) -> np.ndarray:
        """Return the points in the world frame, shape (P, 3), given link poses (L, 4, 4)."""
        T = T_links[self.links]
        return (T[:, :3, :3] @ self.points[:, :, None])[:, :, 0] + T[:, :3, 3]


def default_attractive_links(model: RobotModel) -> List[str]:
    """Child links of the planned joints, then tool frames fixed below the last of them.

    Points that no planned joint moves (on the first joint's axis, for instance) are dropped
    by ``attractive_control_points``.
    """
    links = []
    for joint in model.joint_names:
        link = model.child_link(joint)
        if link not in links:
            links.append(link)
    if links:
        links.extend(link for link in model.fixed_descendants(links[-1]) if link not in links)
    return links


def attractive_control_points(model: RobotModel, params: PlannerParameters) -> ControlPoints:
    """The attractive control points the parameters ask for (or the defaults)."""
    links = list(params.attractive_links) or default_attractive_links(model)
    offsets = (np.array(params.attractive_offsets).reshape(-1, 3) if params.attractive_offsets
               else np.zeros((len(links), 3)))
    gains = (np.array(params.attractive_gains) if params.attractive_gains
             else np.full(len(links), params.attractive_gain))
    indices = np.array([model.link_index(link) for link in links], dtype=int)
    if not params.attractive_links:
        # Keep default points that the planned joints move (at a generic configuration).
        rng = np.random.default_rng(0)
        low, high = model.sampling_bounds()
        q = rng.uniform(low, high)
        T = model.link_pose_array(q)
        p = np.einsum('pij,pj->pi', T[indices, :3, :3], offsets) + T[indices, :3, 3]
        J = model.points_jacobians(q, indices, p)
        keep = np.abs(J).reshape(len(indices), -1).max(axis=1) > 1e-9
        indices, offsets, gains = indices[keep], offsets[keep], gains[keep]
    return ControlPoints(indices, offsets, gains)


def repulsive_control_points(model: RobotModel, params: PlannerParameters) -> ControlPoints:
    """The fixed repulsive control points (in addition to the floating ones)."""
    links = list(params.repulsive_links)
    offsets = (np.array(params.repulsive_offsets).reshape(-1, 3) if params.repulsive_offsets
               else np.zeros((len(links), 3)))
    indices = np.array([model.link_index(link) for link in links], dtype=int)
    return ControlPoints(indices, offsets, np.full(len(links), params.repulsive_gain))


class PotentialField:
    """The workspace potential of one planning problem, mapped to joint space.

    ``torque(q)`` returns τ(q) = Σ_i J_iᵀ F_att,i + Σ_j J_jᵀ F_rep,j (+ the optional
    joint-space pull) together with the potential and the descent metric.
    """

    def __init__(self, world: CollisionWorld, params: PlannerParameters, q_goal: np.ndarray):
        """Place the attractive goals and the per-obstacle ρ0 and η."""
        self.world = world
        self.model = world.model
        self.params = params
        self.q_goal = np.ascontiguousarray(q_goal, dtype=float)
        self.attractive_points = attractive_control_points(self.model, params)
        self.repulsive_points = repulsive_control_points(self.model, params)
        self.goal_positions = self.attractive_points.positions(
            self.model.link_pose_array(self.q_goal))
        names = world.obstacle_names
        influence = np.full(len(names), params.influence_distance)
        for name, distance in zip(params.influence_override_names,
                                  params.influence_override_distances):
            if name in world.obstacle_index:
                influence[world.obstacle_index[name]] = distance
        gain = np.full(len(names), params.repulsive_gain)
        self.goal_scaled_obstacles: List[str] = []
        if params.goal_influence_scaling and len(names):
            # Textbook advice (5.3): obstacles near the goal get a smaller ρ0 and η, so they
            # do not hold the robot off it. ρ0 shrinks to half the goal clearance; η with it.
            for proximity in world.obstacle_proximities(self.q_goal, influence):
                o = proximity.other
                reduced = max(0.5 * proximity.distance, 1e-3)
                if reduced < influence[o]:
                    gain[o] *= (reduced / influence[o]) ** 2
                    influence[o] = reduced
                    self.goal_scaled_obstacles.append(names[o])
        self.influence = influence
        self.obstacle_gain = gain
        self.self_influence = params.influence_distance
        # What the compiled field takes (``kernels.sphere_descent_field``): the attractive
        # points and goals, the spheres, ρ0 and η per active obstacle (the kernels' obstacle
        # columns), the self-proximities' ρ0 and η.
        points = self.attractive_points
        model = self.model
        attractive = kernels.AttractivePoints(
            points.links.astype(np.int64), np.ascontiguousarray(points.points),
            np.ascontiguousarray(points.gains, dtype=float),
            np.ascontiguousarray(self.goal_positions))
        self.kernel_field = kernels.Field(
            self.q_goal, *model.kernel_jacobians, attractive, float(params.switch_distance),
            world.kernel_spheres, world.kernel_obstacles,
            np.ascontiguousarray(influence[world.active_obstacles]),
            np.ascontiguousarray(gain[world.active_obstacles]), bool(params.floating_repulsive),
            bool(world.robot.self_collision), float(self.self_influence),
            float(params.repulsive_gain), _MIN_DISTANCE, float(params.joint_attraction_gain),
            len(model.link_names), self.repulsive_points.links.astype(np.int64),
            np.ascontiguousarray(self.repulsive_points.points, dtype=float))

    def torque(self, q: np.ndarray) -> Tuple[np.ndarray, float, np.ndarray]:
        """τ (n,), the potential U, and the metric M (n, n) at ``q``."""
        return self.evaluate(q)[:3]

    def evaluate(self, q: np.ndarray) -> Tuple[np.ndarray, float, np.ndarray, bool]:
        """τ, U and M at ``q`` (see ``torque``), and whether the robot touches there.

        The floating repulsive points are measured on the links' fitted spheres, and τ, U and
        M summed, in one compiled call (``kernels.sphere_descent_field``, which the compiled
        descent, ``kernels.descend``, calls at each candidate). The contact verdict is the
        descent's check, ``CollisionWorld.in_collision(exact=False)``'s (convex hulls; the
        exact mesh where a mesh link's hull touches): FCL decides the pairs whose spheres
        come within their deviation.
        """
        q = np.asarray(q, float)
        T, z, o = self.model.joint_frames(q)
        extra, touching = self.measured_rows(q)
        tau, U, metric, elements, columns, self_pairs = kernels.sphere_descent_field(
            q, T, z, o, self.kernel_field, extra)
        touching = touching or self.world.sphere_contact(q, elements, columns, self_pairs)
        return tau, U, metric, touching

    def measured_rows(self, q: np.ndarray):
        """The repulsive rows FCL measures at ``q``, and whether a mesh obstacle touches.

        The mesh obstacles' rows (the spheres and points have no analytic distance to a
        mesh), for the floating and the fixed repulsive points: links, points on them, ρ, ∇ρ,
        η, ρ0 (``kernels.descent_field``'s rows). Usually none.
        """
        world = self.world
        if not world.has_mesh_obstacles:
            return _NO_ROWS, False
        T = world.robot.pose(q)
        rows = []
        meshes, touching = world.mesh_obstacle_proximities(self.influence)
        if self.params.floating_repulsive:
            rows.append((meshes.link, meshes.p_world_link, meshes.distance, meshes.direction,
                         self.obstacle_gain[meshes.other], self.influence[meshes.other]))
        if len(self.repulsive_points.links) and len(world.obstacles):
            p_fixed = self.repulsive_points.positions(T)
            for link, point in zip(self.repulsive_points.links, p_fixed):
                for distance, p_obstacle, k in world.point_proximities(point, self.influence,
                                                                       meshes_only=True):
                    rows.append((np.array([link]), point[None], np.array([distance]),
                                 away(point, p_obstacle, T[link, :3, 3])[None],
                                 self.obstacle_gain[k:k + 1], self.influence[k:k + 1]))
        if not rows:
            return _NO_ROWS, touching
        return kernels.RepulsiveRows(*(np.concatenate(column) for column in zip(*rows))), \
            touching


# A two-joint arm of boxes: the compiled kernels take any robot's arrays with the same types,
# so loading them for this one loads them for every robot.
_KERNEL_LOAD_URDF = """<robot name="kernel_load">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <link name="l1"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.1 0.1"/>
    </geometry></collision></link>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.2" velocity="1"
    effort="1"/></joint>
  <link name="l2"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.1 0.1"/>
    </geometry></collision></link>
</robot>"""


def load_compiled_kernels() -> None:
    """Run every compiled kernel once (``kernels``): a descent near a box with a small arm.

    A process's first call of each kernel loads it from numba's cache, or compiles it (about
    22 s, once per install, when the cache is missing or older than the source): the node
    does this at start, before its first goal.
    """
    model = RobotModel.from_urdf_string(_KERNEL_LOAD_URDF)
    robot = RobotGeometry(model, sample_always_colliding=0)
    q = np.array([0.3, 0.1])
    tool = model.link_pose_array(q)[-1, :3, 3]
    world = CollisionWorld(robot, [Obstacle('kernel_load', 'box', pose_matrix(tool + 0.05),
                                            size=(0.05, 0.05, 0.05))])
    # No time limit: compiling the field's kernels inside the descent's first evaluation
    # takes longer than a plan's budget, and the descent's loop must still run.
    params = PlannerParameters().replace(time_limit=3600.0)
    Planner(world, params)._descend(PotentialField(world, params, q), np.zeros(2), q,
                                    _Budget(params), {})
    world.in_collision(q, exact=False)  # the search's check (kernels.first_sphere_contact)
    model.points_jacobians(q, np.array([1]), tool[None])


class _Budget:
    """Time and iteration budget shared by the phases of one plan."""

    def __init__(self, params: PlannerParameters, should_stop=None):
        self.start = time.perf_counter()
        self.deadline = self.start + params.time_limit
        self.max_iterations = params.max_iterations
        self.iterations = 0
        self.should_stop = should_stop

    def spent(self) -> bool:
        return (time.perf_counter() >= self.deadline
                or (self.should_stop is not None and self.should_stop()))

    def elapsed(self) -> float:
        return time.perf_counter() - self.start


class Planner:
    """Plans collision-free paths for one robot among one set of obstacles."""

    def __init__(self, world: CollisionWorld, params: PlannerParameters):
        """Keep the world and parameters; planned joints come from the world's model."""
        self.world = world
        self.model = world.model
        self.params = params
        robot = world.robot
        self._element_levers = robot.element_levers  # (n, E)
        self.lever_arms = np.maximum(robot.link_levers.max(axis=1), 1e-3)
        pair_a, pair_b = robot.self_element_pairs
        self._pair_a, self._pair_b = pair_a, pair_b
        # Joints that carry both elements of a checked pair together do not change their
        # distance: (P, n) masks of the joints that do.
        self._pair_joints = robot.pair_joints
        self._element_joints = (self._element_levers > 0.0).T.astype(float)  # (E, n)
        # The tool's attractive points (those on the link of the last one), which the escape
        # trees' retreat and lift move; None without attractive points.
        points = attractive_control_points(self.model, params)
        on_tool = points.links == points.links[-1] if len(points.links) else None
        self._tool_points = None if on_tool is None else ControlPoints(
            points.links[on_tool], points.points[on_tool], points.gains[on_tool])

    @property
    def _search_resolution(self) -> float:
        """Robot-point motion between the search's checked configurations [m]."""
        return max(self.params.collision_resolution, _SEARCH_RESOLUTION)

    # --- validity ----------------------------------------------------------------------

    def motion_valid(self, q_a: np.ndarray, q_b: np.ndarray, resolution: float,
                     exact: bool = True, rigorous: bool = False, padding: float = 0.0) -> bool:
        """True when the straight joint-space motion q_a → q_b is free (q_a not checked).

        ``padding`` (search checks only): closer than this to an obstacle counts as contact.

        For the search: configurations at most ``resolution`` of robot-point motion apart
        (bounded through the lever arms) are checked, in bisection order, in one compiled
        pass screened on the fitted spheres (``CollisionWorld.first_collision``). (Trying
        first to certify the whole segment from the distances at q_a, as the rigorous check
        does, cost more than the pass: MotionBenchMaker plans median 105 -> 67 ms without.)

        ``rigorous`` (how returned paths are verified): conservative advancement, so that no
        contact can hide between two checks. At a checked configuration every distance
        that may close (each link element to the obstacles, each checked element pair) is
        bounded from below on the convex hulls, which contain the exact meshes, and divided
        by how fast the motion can close it: 0.8 of that fraction of the motion, either way,
        is free of that contact (the margin covers FCL's small distance errors). The
        bounds are first taken in one batch at configurations ``_CERTIFY_SPACING`` apart,
        FCL measuring the pairs whose free spans do not meet (``_uncertified``); stretches
        left open are advanced one step at a time, each to 0.8 of the smallest fraction.
        Where the hulls touch, the exact meshes decide at that configuration and the check
        continues at ``resolution`` steps of robot-point motion (only non-convex links get
        there). A motion that comes within ``_MIN_VERIFIED_CLEARANCE`` of contact is
        refused: it cannot be told from one that touches.
        """
        delta = np.asarray(q_b, float) - np.asarray(q_a, float)
        total = float(np.abs(delta) @ self.lever_arms)  # bound of any point's travel [m]
        if rigorous:
            return self._verified_motion(q_a, delta, total, resolution)
        steps = max(1, int(math.ceil(total / resolution)))
        configurations = q_a + np.outer(np.array(_bisection_order(steps)) / steps, delta)
        return self.world.first_collision(configurations, exact=exact, padding=padding) < 0

    def _shortcut_motion_valid(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        """The search's check of a shortcut move: convex hulls, ``shortcut_clearance`` kept.

        Shortcuts, detours and the direct motion to the goal use it alike.
        """
        return self.motion_valid(q_a, q_b, self._search_resolution, exact=False,
                                 padding=self.params.shortcut_clearance)

    def _safe_fraction(self, q: np.ndarray, delta: np.ndarray, remaining: float) -> float:
        """How much of the motion ``delta`` may follow ``q`` with no contact (a fraction).

        Along q + s·delta a link point moves at speed at most Σ_k |Δq_k|·r_k, with r_k its
        distance from joint k's axis; r_k is measured at q (element bounding spheres) and
        grows by at most the point's motion relative to that axis (bounded by the chain
        lengths), so a point travels at most s·A + s²·B/2. Two links close at most at the
        speeds of the joints between them (joints above both carry them together). Each
        distance that may close gives its own fraction; 0.8 of the smallest is returned
        (the margin covers FCL's small distance errors). 0 when the hulls touch, -1 when
        closer than _MIN_VERIFIED_CLEARANCE. The same bound holds for the motion -delta.

        Distances start as cheap lower bounds; FCL measures the pair with the smallest
        fraction, best first, until the smallest is measured or reaches ``remaining``:
        only the few pairs that limit the step cost an FCL call.
        """
        T_links = self.world.robot.pose(q)
        distances, speeds, growths = self._closing_bounds(q[None], T_links[None], delta)
        distances, speeds = distances[0], speeds[0]
        fractions = _travel_fractions(distances, speeds, growths)
        measured = np.zeros(len(distances), dtype=bool)
        enough = remaining / 0.8
        while len(fractions):
            k = int(np.argmin(fractions))
            if measured[k] or fractions[k] >= enough:
                break
            distance = self._measure(k)
            if distance <= 0.0:
                return 0.0
            if distance < _MIN_VERIFIED_CLEARANCE:
                return -1.0
            measured[k] = True
            fractions[k] = _travel_fraction(distance, float(speeds[k]), float(growths[k]))
        return 0.8 * float(fractions.min(initial=np.inf))

    def _closing_bounds(self, Q: np.ndarray, T_links: np.ndarray, delta: np.ndarray):
        """Distance bounds and travel bounds along ±delta at configurations Q (K, n).

        One flat list per configuration, element-obstacle pairs (columns
        ``active_obstacles``) then checked element pairs: lower bounds of the distances
        without FCL (``CollisionWorld.contact_bounds``) (K, M), and the travel
        s·speed + s²·growth/2 that can close each: speed (K, M), growth (M,) [m].
        ``_measure`` replaces a bound by its FCL distance.
        """
        world, robot = self.world, self.world.robot
        magnitude = np.abs(delta)
        K = len(Q)
        if K == 1:  # the posed configuration, whose bounds are cached
            gaps, pair_gaps = (bounds[None] for bounds in world.contact_bounds(Q[0]))
        else:
            # Configurations _CERTIFY_SPACING apart: a bound beyond the spacing already
            # clears its pair to the neighbours, so refining farther pairs buys no fewer
            # FCL calls (0.1 m: verification 34 ms, 0.02 m: 24 ms, the same FCL calls).
            gaps, pair_gaps = world.batch_contact_bounds(T_links, _CERTIFY_SPACING)
        levers = self.model.axis_lever_arms(Q, robot.element_links,
                                            robot.element_sphere_centres(T_links),
                                            robot.element_radii)  # (K, E, n)
        bound = magnitude @ self._element_levers  # chain-length speed bound (E,)
        speed = levers @ magnitude  # (K, E)
        growth = (self._element_joints @ magnitude) * bound
        pair_joints = self._pair_joints * magnitude  # (P, n)
        a, b = self._pair_a, self._pair_b
        pair_speed = np.sum(pair_joints * (levers[:, a] + levers[:, b]), axis=2)
        pair_growth = pair_joints.sum(axis=1) * (bound[a] + bound[b])
        obstacles = gaps.shape[2]
        distances = np.concatenate([gaps.reshape(K, -1), pair_gaps], axis=1)
        speeds = np.concatenate([np.repeat(speed, obstacles, axis=1), pair_speed], axis=1)
        growths = np.concatenate([np.repeat(growth, obstacles), pair_growth])
        return distances, speeds, growths

    def _measure(self, entry: int) -> float:
        """FCL distance at the posed configuration of an entry of ``_closing_bounds``."""
        world = self.world
        obstacles = len(world.active_obstacles)
        pairs = len(self.world.robot.element_links) * obstacles
        if entry < pairs:
            element, column = divmod(entry, obstacles)
            return world.obstacle_distance(element, int(world.active_obstacles[column]))
        return world.robot.pair_distance(entry - pairs)

    def _uncertified(self, q_a: np.ndarray, delta: np.ndarray, total: float
                     ) -> List[Tuple[float, float]]:
        """Stretches [s0, s1] of q_a + s·delta, s in [0, 1], that batched bounds leave open.

        At configurations ``_CERTIFY_SPACING`` of robot-point motion apart, each distance
        bound gives the fraction of the motion it stays open for, forward and backward
        (0.8 of ``_safe_fraction``'s bounds): a configuration clears a pair over
        [s - f, s + f]. Sweeping along the motion, a pair whose cleared span ends before the
        next configuration's begins is measured by FCL there, then at that next one; spans
        still apart, and configurations in or near contact, leave the stretch between the
        two configurations open (merged, in order). One measurement of a pair that only the
        wrist joints move clears it over many configurations.
        """
        intervals = max(1, int(math.ceil(total / _CERTIFY_SPACING)))
        s = np.linspace(0.0, 1.0, intervals + 1)
        Q = q_a + s[:, None] * delta
        poses = self.model.link_pose_batch(Q)
        distances, speeds, growths = self._closing_bounds(Q, poses, delta)
        K, M = distances.shape
        fractions = 0.8 * _travel_fractions(
            distances.ravel(), speeds.ravel(), np.broadcast_to(growths, (K, M)).ravel()
        ).reshape(K, M)
        # Only the pairs that two neighbours' bounds do not clear need the sweep.
        columns = np.nonzero((fractions[:-1] + fractions[1:] < 1.0 / intervals).any(axis=0))[0]
        if not len(columns):
            return []
        robot = self.world.robot
        elements = robot.element_poses(poses)
        fractions = fractions[:, columns]
        measured = np.zeros(fractions.shape, dtype=bool)

        def measure(k, which):
            """Replace the bounds of columns ``which`` at configuration k by FCL's."""
            robot.pose(Q[k], poses[k], (elements[0][k], elements[1][k]))
            for c in which.tolist():
                entry = int(columns[c])
                distance = self._measure(entry)
                measured[k, c] = True
                if distance < _MIN_VERIFIED_CLEARANCE:
                    fractions[k] = 0.0  # contact or nearly: stepwise advancement decides
                    measured[k] = True
                    return
                fractions[k, c] = 0.8 * _travel_fraction(
                    distance, float(speeds[k, entry]), float(growths[entry]))

        reach = fractions[0].copy()  # per pair, cleared over [0, reach]
        stretches: List[Tuple[float, float]] = []
        for k in range(1, K):
            apart = np.nonzero(s[k] - fractions[k] > reach)[0]
            if len(apart):
                for j in (k - 1, k):
                    todo = apart[~measured[j, apart]]
                    if len(todo):
                        measure(j, todo)
                    reach[apart] = np.maximum(reach[apart], s[k - 1] + fractions[k - 1, apart])
                    apart = apart[s[k] - fractions[k, apart] > reach[apart]]
                    if not len(apart):
                        break
                if len(apart):
                    if stretches and stretches[-1][1] == s[k - 1]:
                        stretches[-1] = (stretches[-1][0], float(s[k]))
                    else:
                        stretches.append((float(s[k - 1]), float(s[k])))
                    reach[apart] = s[k]
            reach = np.maximum(reach, s[k] + fractions[k])
        return stretches

    def _verified_motion(self, q_a, delta, total, resolution) -> bool:
        """Batched bounds, then conservative advancement where needed; see ``motion_valid``."""
        return all(self._advance(q_a, delta, total, resolution, begin, end)
                   for begin, end in self._uncertified(q_a, delta, total))

    def _advance(self, q_a, delta, total, resolution, s: float, end: float) -> bool:
        """Conservative advancement along q_a + s·delta from ``s`` to ``end``, both checked."""
        while True:
            q = q_a + delta * s
            fraction = self._safe_fraction(q, delta, end - s)
            if fraction < 0.0:
                return False
            if fraction == 0.0:
                if self.world.in_collision(q, exact=True):
                    return False
                fraction = resolution / total
            if s >= end:
                return True
            s = min(s + fraction, end)

    def path_valid(self, path: np.ndarray, first: int = 0) -> Tuple[bool, int]:
        """Check a path exactly at ``collision_resolution``; (valid, first bad segment).

        ``first``: segments before it are known valid (checked before) and are skipped.
        """
        resolution = self.params.collision_resolution
        model = self.model
        for i in range(first, len(path)):
            q = path[i]
            if not model.within_limits(q) or self.world.in_collision(q, exact=True):
                return False, max(i - 1, 0)
        for i in range(first, len(path) - 1):
            if not self.motion_valid(path[i], path[i + 1], resolution, exact=True,
                                     rigorous=True):
                return False, i
        return True, -1

    def path_clearance(self, path: np.ndarray) -> float:
        """Smallest robot-obstacle distance over the path's configurations [m].

        Measured on the links' convex hulls, which contain the exact meshes: a lower bound of
        the exact clearance (equal to it for convex link meshes such as the Panda's).
        """
        if not len(self.world.obstacles):
            return float('inf')
        return self.world.clearance(np.asarray(path), exact=False)

    # --- planning ----------------------------------------------------------------------

    def plan(self, start: np.ndarray, goal: np.ndarray, should_stop=None,
             measure_clearance: bool = True) -> PlanResult:
        """Plan from ``start`` to ``goal`` (planned-joint vectors).

        Args:
            start: start configuration (n,).
            goal: goal configuration (n,).
            should_stop: optional callable; True pre-empts the plan.
            measure_clearance: measure the reached trajectory's ``min_clearance`` (else NaN):
                the node publishes the trajectory first and measures it after
                (``path_clearance``), 3-6 ms sooner.

        Returns:
            A PlanResult; its path and trajectory, when reached, have been verified.
        """
        params, model = self.params, self.model
        names = model.joint_names
        budget = _Budget(params, should_stop)
        start = np.asarray(start, float).reshape(-1)
        goal = np.asarray(goal, float).reshape(-1)
        early = self._check_endpoints(start, goal)
        if early is not None:
            status, message = early
            return PlanResult(status, message, names, start[None].copy(),
                              planning_time=budget.elapsed())
        field_ = PotentialField(self.world, params, goal)
        rng = np.random.default_rng(params.random_seed)
        stats = {'descents': 0, 'random_walks': 0, 'tree_nodes': 0, 'repairs': 0}
        # The shortcut's first check joins the path's ends; where it passes, every descent
        # path ends shortcut to [start, goal]. Checked first, the descent is not needed.
        direct = params.try_direct_motion and self._shortcut_motion_valid(start, goal)
        if direct:
            path, reason = [start.copy(), goal.copy()], REACHED
        else:
            path, reason = self._descend(field_, start, goal, budget, stats)
            stats['descents'] += 1
        if reason != REACHED and params.escape_local_minima and not budget.spent():
            path, reason = self._escape(field_, path, goal, budget, rng, stats)
        if reason == REACHED:
            path, reason = self._finish_path(np.array(path), field_, goal, budget, rng, stats)
        path = np.array(path)
        if reason != REACHED:
            return self._failure(reason, path, goal, budget, stats)
        velocity = model.velocity_limits * params.velocity_scaling
        trajectory = time_parameterize(path, velocity, params.acceleration_limit,
                                       params.trajectory_sample_time)
        clearance = self.path_clearance(trajectory.positions) if measure_clearance else \
            float('nan')
        length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
        route = 'by the straight joint-space motion, which is free (0 iterations)' \
            if direct else \
            (f'in {budget.iterations} iterations ({stats["descents"]} descents, '
             f'{stats["random_walks"]} random walks, {stats["tree_nodes"]} tree nodes)')
        return PlanResult(
            REACHED, f'goal reached {route}; path of {len(path)} waypoints, '
            f'{length:.3f} rad, {trajectory.duration:.2f} s',
            names, path, budget.iterations, budget.elapsed(), clearance, trajectory, length,
            stats)

    def _check_endpoints(self, start, goal):
        model, world = self.model, self.world
        n = model.dof
        for label, q in (('start', start), ('goal', goal)):
            if q.shape != (n,):
                return INVALID_INPUT, (f'{label} has {q.size} values but {n} joints are '
                                       f'planned ({list(model.joint_names)})')
            if not np.all(np.isfinite(q)):
                return INVALID_INPUT, f'{label} holds a non-finite value: {q.tolist()}'
        for label, q, status in (('start', start, START_OUT_OF_LIMITS),
                                 ('goal', goal, GOAL_OUT_OF_LIMITS)):
            bad = [f'{name}={value:.4f} not in [{lo:.4f}, {hi:.4f}]' for name, value, lo, hi in
                   zip(model.joint_names, q, model.lower_limits, model.upper_limits)
                   if not lo <= value <= hi]
            if bad:
                return status, f'{label} is outside the joint limits: ' + '; '.join(bad)
        for label, q, status in (('start', start, START_IN_COLLISION),
                                 ('goal', goal, GOAL_IN_COLLISION)):
            if world.in_collision(q, exact=True):
                return status, f'{label} configuration is in collision: {self._contact(q)}'
        return None

    def _contact(self, q) -> str:
        """Words naming what touches what at ``q``."""
        world = self.world
        parts = []
        for prox in world.obstacle_proximities(q, np.full(len(world.obstacles), 1e-9)):
            parts.append(f'{world.model.link_names[prox.link]} touches obstacle '
                         f'{world.obstacle_names[prox.other]!r}')
        for prox in world.robot.self_proximities(q, 1e-9):
            parts.append(f'{world.model.link_names[prox.link]} touches '
                         f'{world.model.link_names[prox.other]}')
        return '; '.join(parts) or 'the exact meshes touch (the convex hulls do not say where)'

    def _failure(self, reason, path, goal, budget, stats) -> PlanResult:
        params = self.params
        remaining = float(np.linalg.norm(path[-1] - goal))
        words = {
            LOCAL_MINIMUM: 'stuck in a local minimum of the potential',
            MAX_ITERATIONS: f'iteration limit of {params.max_iterations} reached',
            TIMEOUT: f'time limit of {params.time_limit:g} s reached',
            PREEMPTED: 'pre-empted by a newer request',
        }.get(reason, reason)
        advice = {
            LOCAL_MINIMUM: 'try a larger time_limit, a smaller influence_distance near the '
                           'goal, or an intermediate goal',
            MAX_ITERATIONS: 'raise max_iterations or step_size',
            TIMEOUT: 'raise time_limit or step_size',
        }.get(reason, '')
        return PlanResult(
            reason, f'{words} {remaining:.3f} rad from the goal after {budget.iterations} '
            f'iterations' + (f'; {advice}' if advice else ''), self.model.joint_names, path,
            budget.iterations, budget.elapsed(), self.path_clearance(path[::10]),
            stats=stats)

    # --- the descent -------------------------------------------------------------------

    def _descend(self, field_: PotentialField, q0: np.ndarray, goal: np.ndarray,
                 budget: _Budget, stats, max_iterations: Optional[int] = None):
        """Normalized descent on τ from ``q0``; returns (path, reason).

        Stops at the goal (``reached``, after a checked straight move once within
        ``goal_connect_distance``), on a stall (``local_minimum``), or when the budget ends.
        The steps are taken by the compiled loop (``kernels.descend``, up to
        _DESCENT_CHUNK steps a call); it returns here for what needs Python: FCL's verdict on
        pairs the spheres could not clear, measured rows, the straight move, the budget.
        """
        params, model, world = self.params, self.model, self.world
        n = model.dof
        goal = np.ascontiguousarray(goal, dtype=float)
        limit = max_iterations if max_iterations is not None else params.max_iterations
        allowed = max(min(limit, budget.max_iterations - budget.iterations), 0)
        path = np.empty((min(allowed, _DESCENT_CHUNK) + 1, n))  # grown as the steps need
        path[0] = q0
        counters = np.array([1, 0, 0, 0], dtype=np.int64)
        slot = kernels.Counter  # the counters' slots
        q = np.array(q0, dtype=float)
        tau, _, metric, _ = field_.evaluate(q)
        state = kernels.DescentState(q, np.ascontiguousarray(tau), np.ascontiguousarray(metric),
                                     np.empty(n), np.empty(n), np.empty((n, n)), np.empty(n))
        candidate = state.candidate

        def taken():  # the accepted configurations, apart from the buffer
            return list(path[:counters[slot.FILLED]].copy())

        def settings(connect_below):
            """kernels.descend's settings; a failed straight move is retried 30 % closer."""
            return kernels.Settings(
                model.lower_limits, model.upper_limits, float(params.step_size),
                bool(params.use_metric), float(params.metric_damping),
                float(params.goal_tolerance), float(params.goal_connect_distance),
                connect_below, int(params.stall_window), world.has_mesh_obstacles)

        current = settings(np.inf)
        extra = _NO_ROWS
        resume = kernels.FROM_Q
        while True:
            if resume == kernels.FROM_Q:
                if budget.spent():
                    return taken(), PREEMPTED if (
                        budget.should_stop and budget.should_stop()) else TIMEOUT
                if counters[slot.STEPS] >= allowed:
                    return taken(), MAX_ITERATIONS
                counters[slot.STEP_LIMIT] = min(counters[slot.STEPS] + _DESCENT_CHUNK, allowed)
                if counters[slot.FILLED] + _DESCENT_CHUNK > len(path):
                    path = np.concatenate([path, np.empty((len(path), n))])
            steps = int(counters[slot.STEPS])
            event, elements, columns, self_pairs = kernels.descend(
                resume, state, path, counters, goal, current, model.kernel_kinematics,
                field_.kernel_field, extra)
            budget.iterations += int(counters[slot.STEPS]) - steps
            resume = kernels.FROM_Q
            if event == kernels.AT_GOAL:
                return taken() + [goal.copy()], REACHED
            if event == kernels.NEAR_GOAL:
                current = settings(0.7 * float(np.linalg.norm(goal - q)))
                if self.motion_valid(q, goal, self._search_resolution, exact=False):
                    return taken() + [goal.copy()], REACHED
            elif event == kernels.STALLED:
                return taken(), LOCAL_MINIMUM
            elif event == kernels.NEEDS_ROWS:
                extra, touching = field_.measured_rows(candidate)
                resume = kernels.CANDIDATE_TOUCHING if touching else kernels.CANDIDATE_ROWS
            elif event == kernels.NEEDS_VERDICT:
                touching = world.sphere_contact(candidate, elements, columns, self_pairs)
                resume = kernels.CANDIDATE_TOUCHING if touching else kernels.CANDIDATE_CLEAR

    # --- escapes -----------------------------------------------------------------------

    def _escape(self, field_, path, goal, budget, rng, stats):
        """Random walks from the stall, then a bidirectional tree of descents."""
        low, high = self.model.sampling_bounds()
        span = high - low
        best_path = list(path)
        best_error = float(np.linalg.norm(best_path[-1] - goal))
        # Barraquand-Latombe walks sized to the problem: a tenth of each joint's range.
        for walk in range(_RANDOM_WALKS):
            if budget.spent():
                break
            stats['random_walks'] += 1
            walked = self._random_walk(best_path[-1], 0.1 * span * (walk + 1), 15, rng)
            if walked is None:
                continue
            descent, reason = self._descend(field_, walked[-1], goal, budget, stats,
                                            max_iterations=100)
            stats['descents'] += 1
            candidate = best_path + walked[1:] + descent[1:]
            if reason == REACHED:
                return candidate, REACHED
            error = float(np.linalg.norm(candidate[-1] - goal))
            if error < best_error:
                best_path, best_error = candidate, error
        if budget.spent():
            return best_path, TIMEOUT
        tree_path = self._bidirectional_tree(field_, best_path, goal, budget, rng, stats)
        if tree_path is not None:
            return tree_path, REACHED
        return best_path, PREEMPTED if (budget.should_stop and budget.should_stop()) \
            else (LOCAL_MINIMUM if budget.iterations < budget.max_iterations else
                  MAX_ITERATIONS)

    def _random_walk(self, q0, amplitude, steps, rng):
        """A collision-free random walk of ``steps`` moves of at most ±``amplitude``/steps."""
        lower, upper = self.model.lower_limits, self.model.upper_limits
        coarse = self._search_resolution
        walk = [q0]
        q = q0
        for _ in range(steps):
            candidate = np.clip(q + rng.uniform(-1, 1, q.shape) * amplitude / steps * 3,
                                lower, upper)
            if self.motion_valid(q, candidate, coarse, exact=False):
                q = candidate
                walk.append(q)
        return walk if len(walk) > 1 else None

    def _bidirectional_tree(self, field_, start_path, goal, budget, rng, stats):
        """RRT-Connect whose trees also grow by short descents.

        The start tree is seeded with the descent path so far. Each round samples a
        configuration, extends one tree toward it by a straight move, and connects the other
        tree to the new node. Every few rounds a tree's newest node descends instead: the
        trees take turns, each descending toward the other tree's node nearest to it (in the
        field whose goal is that node; reaching it joins the trees), and the other tree then
        tries to connect to where the descent ended. Edges are checked on the convex hulls
        at a coarse resolution; the caller verifies the final path exactly.
        """
        model = self.model
        low, high = model.sampling_bounds()
        coarse = self._search_resolution
        max_step = _TREE_STEP * float(np.linalg.norm(high - low)) / math.sqrt(model.dof)
        # Trees: node arrays and parent indices. The start tree keeps the descent path.
        start_nodes = [np.asarray(q) for q in start_path[::max(1, len(start_path) // 50)]]
        if not np.array_equal(start_nodes[-1], start_path[-1]):
            start_nodes.append(np.asarray(start_path[-1]))
        trees = [
            {'nodes': start_nodes, 'parents': [-1] + list(range(len(start_nodes) - 1))},
            {'nodes': [goal.copy()], 'parents': [-1]},
        ]
        # Both trees also grow from their roots the way a gripper leaves a shelf (_retreat)
        # or, where that is blocked sooner and the trees have not met by round _LIFT_ROUND,
        # a cage (_lift): the trees' random extensions rarely get out of a narrow goal. From
        # the lift's end a descent heads for the other tree's root.
        distance = self.params.goal_retreat_distance
        blocked = []  # the trees whose root's retreat falls short
        for side, tree in enumerate(trees):
            retreat = self._retreat(tree['nodes'][0], distance)
            self._grow_chain(tree, 0, retreat[1:])
            if len(retreat) - 1 < round(distance / _RETREAT_STEP):
                blocked.append(side)
        round_ = 0
        descents = 0
        while not budget.spent():
            round_ += 1
            if round_ == _LIFT_ROUND:
                for side in blocked:
                    end = self._grow_chain(trees[side], 0,
                                           self._lift(trees[side]['nodes'][0])[1:])
                    if end:
                        joined = self._descend_between(trees, side, end, 0, field_, budget,
                                                       stats, _LIFT_DESCENT_ITERATIONS,
                                                       max_step)
                        if joined is not None:
                            return joined
                continue
            if round_ % _DESCENT_EVERY == 0:
                side = descents % 2 if _TWO_WAY_DESCENTS else 0
                descents += 1
                source = len(trees[side]['nodes']) - 1
                # Aim at the other tree where it is nearest (RRT-Connect's idea, by descent):
                # measured on MotionBenchMaker against descending toward the other tree's
                # root, cage 11 -> 13 of 15, two shelf problems lost, the same 101 of 105.
                aim = int(np.argmin(np.linalg.norm(np.array(trees[1 - side]['nodes']) -
                                                   trees[side]['nodes'][source], axis=1)))
                joined = self._descend_between(trees, side, source, aim, field_, budget,
                                               stats, _TREE_DESCENT_ITERATIONS, max_step)
                if joined is not None:
                    return joined
                continue
            a, b = (0, 1) if round_ % 2 else (1, 0)
            sample = rng.uniform(low, high)
            new = self._extend(trees[a], sample, max_step, coarse)
            if new is None:
                continue
            stats['tree_nodes'] += 1
            connected = self._connect(trees[b], trees[a]['nodes'][new], max_step, coarse,
                                      budget)
            if connected is not None:
                stats['tree_nodes'] += 1
                path_a = self._tree_path(trees[a], new)
                path_b = self._tree_path(trees[b], connected)
                joined = path_a + path_b[::-1][1:]
                return joined if a == 0 else joined[::-1]
        return None

    def _descend_between(self, trees, side, source, aim, field_, budget, stats, iterations,
                         max_step):
        """Descend from node ``source`` of ``trees[side]`` toward node ``aim`` of the other.

        The descent's configurations join the tree (every fifth, and its end). Returns the joined
        start-to-goal path when the descent reaches ``aim``, or when the other tree then
        connects to where it ended; None otherwise.
        """
        tree, other = trees[side], trees[1 - side]
        target = other['nodes'][aim]
        aimed = field_ if side == 0 and aim == 0 else \
            PotentialField(self.world, self.params, target)
        descent, reason = self._descend(aimed, tree['nodes'][source], target, budget, stats,
                                        max_iterations=iterations)
        stats['descents'] += 1
        steps = descent[1:]
        chain = steps[::5]
        if steps and (len(steps) - 1) % 5:
            chain.append(steps[-1])  # the end always: a reached descent ends on ``aim``
        parent = self._grow_chain(tree, source, chain)
        joined = None
        if reason == REACHED:  # the descent ends on the other tree's node
            joined = self._tree_path(tree, parent) + self._tree_path(other, aim)[::-1][1:]
        elif parent != source and _TWO_WAY_DESCENTS:
            # The descent's end may see the other tree: try to connect to it.
            connected = self._connect(other, tree['nodes'][parent], max_step,
                                      self._search_resolution, budget)
            if connected is not None:
                joined = self._tree_path(tree, parent) + \
                    self._tree_path(other, connected)[::-1][1:]
        if joined is None:
            return None
        return joined if side == 0 else joined[::-1]

    @staticmethod
    def _grow_chain(tree, parent: int, configurations) -> int:
        """Append ``configurations`` to ``tree`` as a chain below node ``parent``.

        Returns the index of the chain's last node (``parent`` when there are none).
        """
        for q in configurations:
            tree['nodes'].append(np.asarray(q))
            tree['parents'].append(parent)
            parent = len(tree['nodes']) - 1
        return parent

    def _lift(self, q0: np.ndarray) -> List[np.ndarray]:
        """Configurations lifting the tool straight up from ``q0``, then back toward the base.

        The tool point (the first attractive point on the tool link: the TCP in the shipped
        configurations) rises by ``goal_retreat_distance``, then moves horizontally toward
        the base's vertical axis by 1.5 times that, in 1 cm steps that end at the first
        blocked one. Only the point's position is prescribed: the four remaining degrees of
        freedom of a 7-joint arm follow the repulsive field (ρ0 = 0.1 m), projected into the
        null space of the point's Jacobian, by 0.03 rad per step. Measured on the
        MotionBenchMaker cage goals (hand horizontal inside the cage, its wrist housing
        1 cm behind the lower front bar), where every straight retreat, with or without
        the orientation kept, is blocked after 0-2 cm: this lift ends 20-40 cm up and back,
        and a descent from there reaches the start in three of four; a null-space step of
        0.1 rad contorts the arm (ends 1-4 mm from the bars, descents stall).
        """
        model = self.model
        if self._tool_points is None:
            return [np.asarray(q0, float)]
        points = self._tool_points
        tool = ControlPoints(points.links[:1], points.points[:1], points.gains[:1])
        repulsion = PotentialField(self.world, self.params.replace(
            attractive_gain=0.0, joint_attraction_gain=0.0, goal_influence_scaling=False,
            influence_distance=_LIFT_INFLUENCE), q0)  # only its repulsion is used
        up = self._tool_line(q0, tool, np.array([0.0, 0.0, 1.0]),
                             self.params.goal_retreat_distance, repulsion)
        p = tool.positions(model.link_pose_array(up[-1]))[0]
        horizontal = np.array([-p[0], -p[1], 0.0])
        if np.linalg.norm(horizontal) < 1e-6:
            return up
        back = self._tool_line(up[-1], tool, horizontal / np.linalg.norm(horizontal),
                               1.5 * self.params.goal_retreat_distance, repulsion)
        return up + back[1:]

    def _tool_line(self, q0: np.ndarray, tool: ControlPoints, direction: np.ndarray,
                   distance: float, repulsion: Optional[PotentialField] = None
                   ) -> List[np.ndarray]:
        """Configurations moving ``tool``'s points together along ``direction`` from ``q0``.

        Steps of 1 cm (least squares on the points' Jacobians), each checked by the search's
        motion check, end at ``distance``, at the first blocked step or where the points
        stray 5 mm from the line. With a ``repulsion`` field, the arm's remaining freedom
        also follows its torque, projected into the null space of the points' Jacobian, by
        ``_LIFT_NULL_STEP`` per step.
        """
        model = self.model
        path = [np.asarray(q0, float)]
        start = current = tool.positions(model.link_pose_array(path[0]))
        coarse = self._search_resolution
        for k in range(1, int(round(distance / _RETREAT_STEP)) + 1):
            q = path[-1]
            target = start + direction * (k * _RETREAT_STEP)
            jacobian = model.points_jacobians(q, tool.links, current).reshape(-1, model.dof)
            step = np.linalg.lstsq(jacobian, (target - current).reshape(-1), rcond=None)[0]
            if repulsion is not None:
                push = repulsion.evaluate(q)[0]
                push = push - np.linalg.lstsq(jacobian, jacobian @ push, rcond=None)[0]
                size = float(np.linalg.norm(push))
                if size > 1e-12:
                    step = step + (_LIFT_NULL_STEP / size) * push
            q_next = np.clip(q + step, model.lower_limits, model.upper_limits)
            current = tool.positions(model.link_pose_array(q_next))
            if np.abs(current - target).max() > 0.005 or \
                    not self.motion_valid(q, q_next, coarse, exact=False):
                break
            path.append(q_next)
        return path

    def _retreat(self, q0: np.ndarray, distance: float) -> List[np.ndarray]:
        """Configurations moving the tool straight back along its z axis from ``q0``.

        The tool is the link of the last attractive control point (the TCP in the shipped
        configurations, whose z axis points out of the gripper); all its attractive points
        move by the same translation (``_tool_line``'s checked 1 cm steps), so it keeps its
        orientation. Measured on MotionBenchMaker: from the bookshelf goals the tree's straight
        extensions succeed 0-10 times in 150-240 tries, while 30 cm back along -z is free
        and ends 8-21 cm from the shelf.
        """
        tool = self._tool_points
        if distance <= 0.0 or tool is None:
            return [np.asarray(q0, float)]
        back = -self.model.link_pose_array(q0)[tool.links[0], :3, 2]
        return self._tool_line(q0, tool, back, distance)

    def _extend(self, tree, target, max_step, resolution):
        nodes = np.array(tree['nodes'])
        nearest = int(np.argmin(np.linalg.norm(nodes - target, axis=1)))
        q_near = nodes[nearest]
        delta = target - q_near
        distance = float(np.linalg.norm(delta))
        if distance < 1e-9:
            return None
        q_new = q_near + delta * min(1.0, max_step / distance)
        if not self.motion_valid(q_near, q_new, resolution, exact=False):
            return None
        tree['nodes'].append(q_new)
        tree['parents'].append(nearest)
        return len(tree['nodes']) - 1

    def _connect(self, tree, target, max_step, resolution, budget):
        """Extend ``tree`` toward ``target`` until it gets there (its index) or is blocked.

        Gives up (None) when the budget ends: a long connect may take many extensions.
        """
        while not budget.spent():
            nodes = np.array(tree['nodes'])
            nearest = int(np.argmin(np.linalg.norm(nodes - target, axis=1)))
            if float(np.linalg.norm(nodes[nearest] - target)) < 1e-9:
                return nearest
            new = self._extend(tree, target, max_step, resolution)
            if new is None:
                return None
            if float(np.linalg.norm(tree['nodes'][new] - target)) < 1e-9:
                return new
        return None

    @staticmethod
    def _tree_path(tree, index) -> List[np.ndarray]:
        path = []
        while index >= 0:
            path.append(tree['nodes'][index])
            index = tree['parents'][index]
        return path[::-1]

    def _finish_path(self, path, field_, goal, budget, rng, stats):
        """Shortcut a found path, then verify it rigorously; (path, reason).

        Shortcuts are searched with the fast hull checks for at most 15 % of the time limit,
        even past the budget (a jagged descent path would give a slow stop-and-go
        trajectory). The result is verified at ``collision_resolution`` on the exact meshes
        and repaired by detours where a segment fails; failing that, the unshortened path is
        verified instead and repaired where needed.
        """
        params = self.params
        raw = _drop_duplicates(path)
        stats['descent_points'] = len(raw)
        deadline = time.perf_counter() + 0.15 * params.time_limit
        # The search uses hull checks at a coarse resolution; the rigorous check follows.
        velocity = self.model.velocity_limits * params.velocity_scaling
        short = shortcut_path(
            raw, self._shortcut_motion_valid, params.shortcut_iterations, rng, deadline,
            lambda a, b: segment_duration(a, b, velocity, params.acceleration_limit))
        # A failed verification gets its own time for detours: 10 % of the limit for the
        # shortcut path, 5 % more for the unshortened one.
        short, ok = self._verify_and_repair(short, field_, goal, budget, rng, stats,
                                            0.1 * params.time_limit, replan=False)
        if ok:
            return short, REACHED
        stats['shortcuts_rejected'] = stats.get('shortcuts_rejected', 0) + 1
        repaired, ok = self._verify_and_repair(raw, field_, goal, budget, rng, stats,
                                               0.05 * params.time_limit)
        if ok:
            return repaired, REACHED
        return raw, TIMEOUT if budget.spent() else LOCAL_MINIMUM

    def _verify_and_repair(self, path, field_, goal, budget, rng, stats, detour_time,
                           replan=True):
        """Exact dense check of the path, repairing the segments that fail; (path, valid).

        A search segment can graze an obstacle between its coarse checks (seen on
        MotionBenchMaker: a tree edge passing 0.05 mm from a shelf). A failing segment is
        first bypassed by a detour waypoint (``_detour``, for ``detour_time`` seconds from
        the first failure, even past the budget); when none is found and ``replan``, the
        tree re-plans from a few waypoints before it, within the budget.
        """
        path = _drop_duplicates(path)
        first = 0
        detour_deadline = None
        for _ in range(10):
            valid, bad = self.path_valid(path, first)
            if valid:
                return path, True
            stats['repairs'] += 1
            if detour_deadline is None:
                detour_deadline = time.perf_counter() + detour_time
            detour = self._detour(path[bad], path[bad + 1], rng, detour_deadline)
            if detour is not None:
                path = np.insert(path, bad + 1, detour, axis=0)
                first = bad  # the segments before were verified
                continue
            if budget.spent() or not replan:
                return path, False
            # Back off to a configuration a few steps before the bad segment, re-plan to goal.
            keep = max(0, bad - 3)
            prefix = list(path[:keep + 1])
            tail = self._bidirectional_tree(field_, prefix, goal, budget, rng, stats)
            if tail is None:
                return path, False
            path = _drop_duplicates(np.array(tail))
            first = 0
        return path, False

    def _detour(self, q_a, q_b, rng, deadline) -> Optional[np.ndarray]:
        """A waypoint m such that q_a → m → q_b verifies, or None.

        Candidates are the segment's middle displaced at random (seeded), by a radius that
        grows from 0.02 rad to half the segment's length; each is screened by the search's
        checks (with the shortcut clearance) before the rigorous ones.
        """
        params, model = self.params, self.model
        resolution = params.collision_resolution
        middle = 0.5 * (q_a + q_b)
        length = float(np.linalg.norm(q_b - q_a))
        tries = 20
        for attempt in range(tries):
            if time.perf_counter() > deadline:
                return None
            radius = 0.02 + 0.5 * length * attempt / tries
            direction = rng.standard_normal(model.dof)
            candidate = np.clip(middle + radius * direction / np.linalg.norm(direction),
                                model.lower_limits, model.upper_limits)
            if not all(self._shortcut_motion_valid(a, b)
                       for a, b in ((q_a, candidate), (candidate, q_b))):
                continue
            if self.world.in_collision(candidate, exact=True):
                continue
            if all(self.motion_valid(a, b, resolution, exact=True, rigorous=True)
                   for a, b in ((q_a, candidate), (candidate, q_b))):
                return candidate
        return None


def _drop_duplicates(path: np.ndarray) -> np.ndarray:
    keep = [0] + [i for i in range(1, len(path)) if np.any(path[i] != path[i - 1])]
    return np.asarray(path)[keep]


def _bisection_order(steps: int) -> List[int]:
    """1..steps with the end first, then midpoints of ever finer halvings."""
    order, seen = [steps], {steps, 0}
    stride = steps
    while stride > 1:
        stride = max(1, stride // 2)
        for k in range(stride, steps, stride):
            if k not in seen:
                seen.add(k)
                order.append(k)
    order.extend(k for k in range(1, steps) if k not in seen)
    return order


def _travel_fractions(distance: np.ndarray, speed: np.ndarray, growth: np.ndarray
                      ) -> np.ndarray:
    """Per entry, the s with s·speed + s²·growth/2 = distance (inf when nothing closes it)."""
    out = np.full(len(distance), np.inf)
    closing = np.isfinite(distance) & ((speed > 0.0) | (growth > 0.0))
    d, v, g = np.maximum(distance[closing], 0.0), speed[closing], growth[closing]
    with np.errstate(over='ignore', invalid='ignore'):  # absurd scales: see below
        fractions = 2.0 * d / (v + np.sqrt(np.square(v) + 2.0 * g * d))
    # Overflow (distances or speeds near 1e308) gives inf / inf: count it as no fraction.
    fractions[np.isnan(fractions)] = 0.0
    out[closing] = fractions
    return out


def _travel_fraction(distance: float, speed: float, growth: float) -> float:
    """``_travel_fractions`` of one entry, in scalar arithmetic.

    The verification's best-first loop updates one entry per FCL measurement; numpy on
    one-element arrays costs more than the FCL call.
    """
    if not (math.isfinite(distance) and (speed > 0.0 or growth > 0.0)):
        return math.inf
    d = max(distance, 0.0)
    fraction = 2.0 * d / (speed + math.sqrt(speed * speed + 2.0 * growth * d))
    return 0.0 if math.isnan(fraction) else fraction
