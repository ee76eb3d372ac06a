# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The named bundles of arrays that the compiled kernels take.

numba compiles a NamedTuple as a tuple whose fields it reads by name. The classes are
module-level, so that numba's cache can name them in the signatures it stores. Shapes use:
n planned joints, V joint variables (one per movable joint: ``A q + b``), J joints, L links,
E collision elements, S fitted spheres, P checked element pairs, O active obstacles. Lengths
are in metres, angles in radians; a configuration is in radians (revolute joints) and metres
(prismatic joints).
"""

from typing import NamedTuple

import numpy as np


class Kinematics(NamedTuple):
    """Constants of the forward kinematics (``RobotModel.kernel_kinematics``).

    Joints are in depth-first order (parents first). A revolute joint's rotation is
    ``rotation_constant + cos(a) rotation_cosine + sin(a) rotation_sine`` (Rodrigues' formula
    premultiplied by the joint origin's rotation); a prismatic joint adds
    ``value * prismatic_direction`` to its origin's translation.
    """

    A: np.ndarray  # (V, n) float: joint variables = A q + b (held and mimic joints included)
    b: np.ndarray  # (V,) float: the variables' offsets (held joints' values)
    joint_parent: np.ndarray  # (J,) int64: parent link of each joint
    joint_child: np.ndarray  # (J,) int64: child link of each joint (link 0 is the root)
    joint_variable: np.ndarray  # (J,) int64: variable of each joint (0 for fixed joints)
    joint_kind: np.ndarray  # (J,) int64: a ``JointKind``
    joint_origin: np.ndarray  # (J, 4, 4): T_parent_joint, the joint's origin
    rotation_constant: np.ndarray  # (J, 3, 3): R_origin k kᵀ (k: the axis in the joint frame)
    rotation_cosine: np.ndarray  # (J, 3, 3): R_origin (I - k kᵀ)
    rotation_sine: np.ndarray  # (J, 3, 3): R_origin [k]x
    prismatic_direction: np.ndarray  # (J, 3): R_origin k
    axis_links: np.ndarray  # (V,) int64: child link of each variable's joint
    axis_local: np.ndarray  # (V, 3): that joint's unit axis in its child link's frame
    axis_variable: np.ndarray  # (V,) int64: the joint's variable (prismatic travel offsets it)
    axis_prismatic: np.ndarray  # (V,) float: 1.0 for a prismatic joint, 0.0 for a revolute


class Jacobians(NamedTuple):
    """Constants of point Jacobians (``RobotModel.kernel_jacobians``).

    A point's Jacobian over the planned joints is its Jacobian over the variables @ ``A``.
    """

    moves: np.ndarray  # (L, V) bool: whether variable v moves link l
    revolute: np.ndarray  # (V,) bool: whether variable v's joint is revolute (else prismatic)
    A: np.ndarray  # (V, n) float: joint variables = A q + b


class Spheres(NamedTuple):
    """The robot's fitted spheres, element by element (``CollisionWorld.kernel_spheres``).

    An element's spheres are consecutive. Its hull is not farther from an obstacle than its
    spheres less its deviation, so spheres that clear a pair by more than it clear the hull.
    """

    element_links: np.ndarray  # (E,) int64: link of each collision element
    element_centres: np.ndarray  # (E, 3) [m]: bounding-sphere centre, in the link frame
    element_radii: np.ndarray  # (E,) [m]: bounding-sphere radius
    moving: np.ndarray  # (M,) int64: the elements that some planned joint moves
    sphere_starts: np.ndarray  # (E,) int64: each element's first sphere
    sphere_counts: np.ndarray  # (E,) int64: how many spheres each element has
    sphere_links: np.ndarray  # (S,) int64: link of each sphere
    sphere_local: np.ndarray  # (S, 3) [m]: sphere centres, in the link frame
    sphere_radii: np.ndarray  # (S,) [m]: sphere radii
    deviation: np.ndarray  # (E,) [m]: how much nearer than its spheres an element may come
    pair_i: np.ndarray  # (P,) int64: first element of each checked self-collision pair
    pair_j: np.ndarray  # (P,) int64: second element of each checked pair


class Obstacles(NamedTuple):
    """The active obstacles (``CollisionWorld.kernel_obstacles``), one column each."""

    kinds: np.ndarray  # (O,) int64: an ``ObstacleKind``, or -1 for a mesh (FCL measures it)
    rotations: np.ndarray  # (O, 3, 3): R_world_obstacle
    translations: np.ndarray  # (O, 3) [m]: p_world_obstacle
    # (O, 3) [m]: half extents (box), (radius, half length, 0) (cylinder about its z axis),
    # (radius, 0, 0) (sphere)
    sizes: np.ndarray
    bound_centres: np.ndarray  # (O, 3) [m]: bounding-sphere centre, in the world frame
    bound_radii: np.ndarray  # (O,) [m]: bounding-sphere radius


class ObstacleGrid(NamedTuple):
    """The active obstacles' bounding boxes binned in a uniform grid (``BroadPhase.grid``).

    Each obstacle is listed in every cell its world-axes bounding box overlaps; obstacles
    larger than the grid's ``large_radius`` are listed apart and always looked at. Cells
    are numbered ``(i * ny + j) * nz + k``.
    """

    origin: np.ndarray  # (3,) [m]: the lower corner of cell (0, 0, 0)
    cell: float  # [m]: the cells' edge
    shape: np.ndarray  # (3,) int64: cells along x, y, z
    starts: np.ndarray  # (C + 1,) int64: members[starts[c]:starts[c + 1]] lie in cell c
    members: np.ndarray  # (M,) int64: obstacle columns
    large: np.ndarray  # (B,) int64: the columns listed apart
    lows: np.ndarray  # (O, 3) [m]: each obstacle's bounding box, lower corner
    highs: np.ndarray  # (O, 3) [m]: its upper corner


class AttractivePoints(NamedTuple):
    """The attractive control points and their goals (``PotentialField.kernel_field``)."""

    links: np.ndarray  # (K,) int64: link of each point
    local: np.ndarray  # (K, 3) [m]: the points in their links' frames
    gains: np.ndarray  # (K,): attractive gain ζ of each point
    goal_positions: np.ndarray  # (K, 3) [m]: the points at the goal, in the world frame


class Field(NamedTuple):
    """The potential field's constants (``PotentialField.kernel_field``)."""

    q_goal: np.ndarray  # (n,): the goal configuration
    moves: np.ndarray  # (L, V) bool: ``Jacobians.moves``
    revolute: np.ndarray  # (V,) bool: ``Jacobians.revolute``
    A: np.ndarray  # (V, n): ``Jacobians.A``
    attractive: AttractivePoints
    switch_distance: float  # [m]: where the attractive potential turns from quadratic to conic
    spheres: Spheres
    obstacles: Obstacles
    grid: ObstacleGrid  # the obstacles near a point
    cutoff: np.ndarray  # (O,) [m]: influence distance ρ0 of each active obstacle
    obstacle_gain: np.ndarray  # (O,): repulsive gain η of each active obstacle
    floating: bool  # whether the sphere distances repel (else they only find contacts)
    self_collision: bool  # whether the checked element pairs are measured and repel
    self_cutoff: float  # [m]: ρ0 between links
    self_gain: float  # η between links
    min_distance: float  # [m]: floor of ρ, so that the repulsion stays finite in contact
    joint_gain: float  # gain of the joint-space pull toward q_goal (0: none)
    link_count: int  # L
    fixed_links: np.ndarray  # (F,) int64: link of each fixed repulsive point
    fixed_local: np.ndarray  # (F, 3) [m]: the fixed repulsive points in their links' frames


class RepulsiveRows(NamedTuple):
    """Repulsive rows measured outside the kernels: mesh obstacles, R rows."""

    links: np.ndarray  # (R,) int64: link that the row pushes
    points: np.ndarray  # (R, 3) [m]: the pushed point on the link, in the world frame
    distances: np.ndarray  # (R,) [m]: distance ρ to the obstacle
    directions: np.ndarray  # (R, 3): ∇ρ (unit, from the obstacle toward the point)
    gains: np.ndarray  # (R,): repulsive gain η
    influences: np.ndarray  # (R,) [m]: influence distance ρ0


class Settings(NamedTuple):
    """Settings of the compiled descent (``descend``)."""

    lower: np.ndarray  # (n,): lower joint limits
    upper: np.ndarray  # (n,): upper joint limits
    step_size: float  # α: length of a step in configuration space
    use_metric: bool  # whether a step is the damped Gauss-Newton step (else τ's direction)
    damping: float  # λ of the Gauss-Newton step (M + λI)⁻¹ τ
    goal_tolerance: float  # distance to the goal at which q is there (AT_GOAL)
    connect_distance: float  # distance to the goal at which the caller tries the straight move
    connect_below: float  # NEAR_GOAL only below this distance (after a failed straight move)
    window: int  # steps over which a stall is judged
    rows_from_caller: bool  # whether the caller measures each candidate's rows (NEEDS_ROWS)
    # A pose goal (``pose_link`` >= 0) replaces the joint-space goal test: q is there when
    # the link's origin is within ``position_tolerance`` of ``pose_position`` and the angle of
    # R_goalᵀ R within ``orientation_tolerance``; no straight move (NEAR_GOAL) is asked for.
    pose_link: int = -1  # link whose pose is the goal, or -1: the goal is a configuration
    pose_rotation: np.ndarray = np.eye(3)  # (3, 3): R_world_goal
    pose_position: np.ndarray = np.zeros(3)  # (3,) [m]: p_world_goal
    position_tolerance: float = 0.0  # [m]
    orientation_tolerance: float = 0.0  # [rad]; π or more: position only
    pose_lever: float = 0.0  # [m]: weight of the angle in the stall test's pose distance


class DescentState(NamedTuple):
    """The descent's state, arrays that ``descend`` reads and writes in place."""

    q: np.ndarray  # (n,): the current configuration
    tau: np.ndarray  # (n,): τ at q
    metric: np.ndarray  # (n, n): M at q
    candidate: np.ndarray  # (n,): q + step, clipped to the limits
    candidate_tau: np.ndarray  # (n,): τ at the candidate
    candidate_metric: np.ndarray  # (n, n): M at the candidate
    step: np.ndarray  # (n,): the current step


class PathConstraints(NamedTuple):
    """A geometric path sampled on a grid, and its limits (``execution.timing``).

    The path q(s) is known at N + 1 grid points s_0 < ... < s_N by its first two
    derivatives; the motion along it has x = ṡ² (squared path speed) and u = s̈ (path
    acceleration), so that q̇ = q' ṡ and q̈ = q' u + q'' x.
    """

    first: np.ndarray  # (N + 1, n): q'(s_i)
    second: np.ndarray  # (N + 1, n): q''(s_i)
    steps: np.ndarray  # (N,): s_{i+1} - s_i, positive
    acceleration: np.ndarray  # (n,): joint acceleration limits, |q̈| <= them, positive
    max_square_speed: np.ndarray  # (N + 1,): the bound of x at each grid point (velocity)
