# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Planner parameters for the planar polygonal robot (config/planar_polygon.urdf),
# q = (x [m], y [m], theta [rad]), ROS 2 form. Joint-space lengths mix m and rad here.
# ROS cannot infer the type of an empty list, so list parameters that would be empty
# ([] = use the default) are left out and their defaults apply:
#   planned_joints      -> every actuated non-mimic joint (x_joint, y_joint, theta_joint)
#   attractive_gains    -> attractive_gain for every attractive point
#   influence_override_names / influence_override_distances -> influence_distance everywhere
# urdf_path is left out: pass the URDF on the command line or in the scene file.
/**:
  ros__parameters:
    # Attractive control points: three vertices of the 0.4 m x 0.2 m body (Example 5.3);
    # three non-collinear points fix both position and heading.
    attractive_gain: 1.0             # zeta, attractive gain per point [N/m]
    attractive_links: [body, body, body]
    attractive_offsets: [0.2, 0.1, 0.0, -0.2, 0.1, 0.0, 0.2, -0.1, 0.0]  # body frame [m]
    switch_distance: 0.5             # d, quadratic-to-conic switch distance [m]
    # Repulsive control points: the four vertices of the body.
    repulsive_gain: 0.01             # eta, repulsive gain [N m]
    influence_distance: 0.3          # rho0, obstacle distance of influence [m]
    repulsive_links: [body, body, body, body]
    repulsive_offsets: [0.2, 0.1, 0.0, -0.2, 0.1, 0.0, -0.2, -0.1, 0.0, 0.2, -0.1, 0.0]  # [m]
    floating_repulsive: true         # add the body's point closest to an obstacle [bool]
    # Gradient descent.
    step_size: 0.01                  # alpha, step length in joint space [m or rad]
    goal_tolerance: 0.01             # epsilon, joint-space distance to the goal [m or rad]
    max_iterations: 5000             # descent iteration limit [count]
    time_limit: 5.0                  # wall-clock planning budget [s]
    random_seed: 0                   # seed of the random-walk escape [int]
    # Time parameterization.
    velocity_scaling: 1.0            # fraction of the URDF velocity limits, in (0, 1] [-]
    acceleration_limit: 1.0          # joint acceleration limit [m/s^2 or rad/s^2]
