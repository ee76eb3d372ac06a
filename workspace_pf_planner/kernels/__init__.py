# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Compiled inner loops: forward kinematics, the fitted spheres' distances, the descent.

Plain loops compiled by numba (``cache=True``: compiled once per install and loaded from
``__pycache__`` afterwards), where numpy's per-call cost on arrays of a few dozen elements
would set the time. Data crosses into them as the named bundles of ``arrays``, built by
``RobotModel`` (``Kinematics``, ``Jacobians``), ``CollisionWorld`` (``Spheres``,
``Obstacles``) and ``PotentialField`` (``Field``); the integer codes are in ``codes``.

- ``kinematics``: link poses, world joint axes and origins; point Jacobians.
- ``sphere_distances``: the fitted spheres against the analytic obstacles and each other
  (nearest points, the pairs they cannot clear).
- ``field``: τ, U and M of the potential field.
- ``descent``: the descent's loop and its event protocol.
- ``bounds``: lower bounds of element-obstacle distances (bounding spheres, exact shapes,
  cover spheres) and the travel that can close them, for the verification.
- ``pose_ik``: a pose goal's goal-configuration descents (the tool's attraction alone).
- ``obstacle_grid``: the obstacles near a point (a uniform grid of their world-axes boxes).
- ``path_timing``: the time-optimal path speed within joint velocity and acceleration
  limits (TOPP-RA), for the trajectory's timing.

numba checks a cached kernel against its own source file only: after editing a module that
others call (``kinematics``, ``sphere_distances``, ``field``), delete this package's
``__pycache__`` so that the callers compile again.
"""

from .arrays import (AttractivePoints, DescentState, Field, Jacobians, Kinematics, ObstacleGrid,
                     Obstacles, PathConstraints, RepulsiveRows, Settings, Spheres)
from .bounds import (closing_terms, ClosingTerms, column_reach, element_lever_arms, ElementCovers,
                     entry_fractions, entry_reaches, near_obstacle_bounds, obstacle_bounds,
                     open_chords,
                     open_entries, open_obstacle_chords, open_obstacle_entries)
from .codes import Counter, Event, JointKind, ObstacleKind, Resume
from .descent import descend
from .field import descent_field, sphere_descent_field
from .kinematics import forward_kinematics, point_jacobians
from .obstacle_grid import build_obstacle_grid, grid_candidates
from .path_timing import time_optimal_squared_speeds
from .pose_ik import pose_seed_descents
from .sphere_distances import (first_sphere_contact, sphere_obstacle_proximities,
                               sphere_self_proximities)

# The codes by the names the callers use.
JOINT_FIXED, JOINT_REVOLUTE, JOINT_PRISMATIC = JointKind
BOX, CYLINDER, SPHERE = ObstacleKind
STEPPED, AT_GOAL, NEAR_GOAL, STALLED, NEEDS_VERDICT, NEEDS_ROWS = Event
FROM_Q, CANDIDATE_CLEAR, CANDIDATE_TOUCHING, CANDIDATE_ROWS = Resume

__all__ = [
    'AT_GOAL', 'AttractivePoints', 'BOX', 'build_obstacle_grid', 'CANDIDATE_CLEAR',
    'CANDIDATE_ROWS', 'CANDIDATE_TOUCHING', 'closing_terms', 'ClosingTerms', 'column_reach',
    'Counter', 'CYLINDER', 'descend', 'descent_field', 'DescentState', 'element_lever_arms',
    'ElementCovers', 'entry_fractions', 'entry_reaches', 'Event', 'Field', 'first_sphere_contact',
    'forward_kinematics', 'FROM_Q', 'grid_candidates', 'Jacobians', 'JOINT_FIXED',
    'JOINT_PRISMATIC', 'JOINT_REVOLUTE', 'JointKind', 'Kinematics', 'NEAR_GOAL',
    'near_obstacle_bounds', 'NEEDS_ROWS', 'NEEDS_VERDICT', 'obstacle_bounds', 'ObstacleGrid',
    'ObstacleKind', 'Obstacles', 'open_chords', 'open_entries', 'open_obstacle_chords',
    'open_obstacle_entries', 'PathConstraints',
    'point_jacobians', 'pose_seed_descents', 'RepulsiveRows', 'Resume', 'Settings', 'SPHERE',
    'sphere_descent_field', 'sphere_obstacle_proximities', 'sphere_self_proximities', 'Spheres',
    'STALLED', 'STEPPED', 'time_optimal_squared_speeds',
]
