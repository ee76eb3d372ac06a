# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The workspace potential of one problem mapped to joint space: τ = Σ Jᵀ F (docs/METHOD.md).

Attractive control points are pulled to their positions at the goal, floating repulsive points
pushed from obstacles, every force mapped to joint space by its point's Jacobian transpose and
summed there. The descent's metric, the joint-space pull toward the goal configuration and the
smaller ρ0 and η of obstacles near the goal are parameters (``PlannerParameters``).
"""

from typing import List, NamedTuple, Optional, Tuple

import numpy as np

from .. import kernels
from ..collision.distances import away
from ..collision.world import CollisionWorld
from ..params import PlannerParameters
from .control_points import (attractive_control_points, ControlPoints,
                             repulsive_control_points)

# Floor of ρ for the repulsive force [m]: contact must not divide by zero.
MIN_DISTANCE = 1e-4
# A pose goal's obstacles within TOOL_RADIUS [m] of the tool's targets (plus ρ0) get the
# influence distance POSE_NEAR_INFLUENCE [m].
TOOL_RADIUS = 0.15
POSE_NEAR_INFLUENCE = 0.01
# No extra repulsive rows (see PotentialField.evaluate).
NO_ROWS = kernels.RepulsiveRows(np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0),
                                np.zeros((0, 3)), np.zeros(0), np.zeros(0))


class FieldValue(NamedTuple):
    """The field at one configuration."""

    torque: np.ndarray  # τ (n,)
    potential: float  # U
    metric: np.ndarray  # M (n, n), the descent's preconditioner


class FieldSample(NamedTuple):
    """The field at one configuration, and whether the robot touches an obstacle there."""

    torque: np.ndarray  # τ (n,)
    potential: float  # U
    metric: np.ndarray  # M (n, n)
    touching: bool


class PotentialField:
    """The workspace potential of one planning problem, mapped to joint space.

    ``torque(q)`` returns τ(q) = Σ_i J_iᵀ F_att,i + Σ_j J_jᵀ F_rep,j (+ the optional
    joint-space pull) together with the potential and the descent metric.
    """

    def __init__(self, world: CollisionWorld, params: PlannerParameters, q_goal: np.ndarray,
                 targets: Optional[Tuple[ControlPoints, np.ndarray]] = None,
                 joint_gain: Optional[float] = None, scale_at: Optional[np.ndarray] = None):
        """Place the attractive goals and the per-obstacle ρ0 and η.

        Args:
            world: the collision world.
            params: the planner's parameters.
            q_goal: the goal configuration (n,); with ``targets``, the configuration that the
                joint-space pull draws toward (a pose goal's posture).
            targets: optional attractive points and their targets (P, 3) [m] in place of
                the parameters' points at ``q_goal`` (a pose goal's tool points); obstacles
                are then not scaled near the goal (there is no goal configuration to measure).
            joint_gain: the joint-space pull's gain; None: ``joint_attraction_gain``.
            scale_at: with ``targets``, a configuration near the targets (where a descent
                stalled short of them): obstacles and link pairs near it get the smaller ρ0
                and η that obstacles near a goal configuration get.
        """
        self.world = world
        self.model = world.model
        self.params = params
        self.q_goal = np.ascontiguousarray(q_goal, dtype=float)
        if targets is None:
            self.attractive_points = attractive_control_points(self.model, params)
            self.goal_positions = self.attractive_points.positions(
                self.model.link_pose_array(self.q_goal))
        else:
            self.attractive_points, self.goal_positions = targets
        self.repulsive_points = repulsive_control_points(self.model, params)
        names = world.obstacle_names
        influence = np.full(len(names), params.influence_distance)
        for name, distance in zip(params.influence_override_names,
                                  params.influence_override_distances):
            if name in world.obstacle_index:
                influence[world.obstacle_index[name]] = distance
        gain = np.full(len(names), params.repulsive_gain)
        self.goal_scaled_obstacles: List[str] = []
        near_goal = self.q_goal if targets is None else scale_at
        self_gain = float(params.repulsive_gain)
        self.self_influence = params.influence_distance
        if params.goal_influence_scaling and targets is not None and scale_at is not None \
                and world.robot.self_collision:
            # As for obstacles below: link pairs near the pose hold the tool off it otherwise.
            near = [p.distance for p in world.robot.self_proximities(scale_at,
                                                                     self.self_influence)]
            if near:
                reduced = max(0.5 * min(near), 1e-3)
                self_gain *= (reduced / self.self_influence) ** 2
                self.self_influence = reduced
        if params.goal_influence_scaling and len(names) and targets is not None:
            # No goal configuration to measure: obstacles near the targets (within the
            # tool's size) get the small ρ0 of POSE_NEAR_INFLUENCE, η with it, so that a
            # pose in a shelf or a cage is not held off.
            for point in self.goal_positions:
                for _, _, o in world.point_proximities(point, influence + TOOL_RADIUS):
                    if POSE_NEAR_INFLUENCE < influence[o]:
                        gain[o] *= (POSE_NEAR_INFLUENCE / influence[o]) ** 2
                        influence[o] = POSE_NEAR_INFLUENCE
                        self.goal_scaled_obstacles.append(names[o])
        if params.goal_influence_scaling and len(names) and near_goal is not None:
            # Textbook advice (5.3): obstacles near the goal get a smaller ρ0 and η, so they
            # do not hold the robot off it. ρ0 shrinks to half the goal clearance; η with it.
            for proximity in world.obstacle_proximities(near_goal, influence):
                o = proximity.other
                reduced = max(0.5 * proximity.distance, 1e-3)
                if reduced < influence[o]:
                    gain[o] *= (reduced / influence[o]) ** 2
                    influence[o] = reduced
                    self.goal_scaled_obstacles.append(names[o])
        self.influence = influence
        self.obstacle_gain = gain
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
            world.kernel_spheres, world.kernel_obstacles, world.broad_phase.grid,
            np.ascontiguousarray(influence[world.active_obstacles]),
            np.ascontiguousarray(gain[world.active_obstacles]), bool(params.floating_repulsive),
            bool(world.robot.self_collision), float(self.self_influence),
            self_gain, MIN_DISTANCE,
            float(params.joint_attraction_gain if joint_gain is None else joint_gain),
            len(model.link_names), self.repulsive_points.links.astype(np.int64),
            np.ascontiguousarray(self.repulsive_points.points, dtype=float))

    def torque(self, q: np.ndarray) -> FieldValue:
        """Return τ (n,), the potential U and the metric M (n, n) at ``q``."""
        return FieldValue(*self.evaluate(q)[:3])

    def evaluate(self, q: np.ndarray) -> FieldSample:
        """Return τ, U and M at ``q`` (see ``torque``), and whether the robot touches there.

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
        return FieldSample(tau, U, metric, touching)

    def measured_rows(self, q: np.ndarray):
        """Return the repulsive rows FCL measures at ``q``, and whether a mesh obstacle touches.

        The mesh obstacles' rows (the spheres and points have no analytic distance to a
        mesh), for the floating and the fixed repulsive points: links, points on them, ρ, ∇ρ,
        η, ρ0 (``kernels.descent_field``'s rows). Usually none.
        """
        world = self.world
        if not world.has_mesh_obstacles:
            return NO_ROWS, False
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
            return NO_ROWS, touching
        return kernels.RepulsiveRows(*(np.concatenate(column) for column in zip(*rows))), \
            touching
