# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Planner parameters for the two-link planar arm (config/two_link.urdf), ROS 2 form.
# ROS cannot infer the type of an empty list, so list parameters that would be empty
# ([] = use the default) are left out and their defaults apply:
#   planned_joints      -> every actuated non-mimic joint (joint1, joint2)
#   attractive_gains    -> attractive_gain for every attractive point
#   influence_override_names / influence_override_distances -> influence_distance everywhere
# urdf_path is left out as well: the installed share path is unknown when this file is written;
# pass the URDF on the command line, in the scene file, or as a parameter override.
/**:
  ros__parameters:
    # Attractive control points a_i: links and points in each link's frame.
    attractive_gain: 1.0             # zeta, attractive gain per point [N/m]
    attractive_links: [link2, tool_link]   # a1 = elbow (link2 origin), a2 = tip
    attractive_offsets: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]   # 3 per attractive link, link frame [m]
    switch_distance: 0.5             # d, quadratic-to-conic switch distance [m]
    # Repulsive control points: middle of link1, elbow, middle of link2, tip.
    repulsive_gain: 0.01             # eta, repulsive gain [N m]
    influence_distance: 0.3          # rho0, obstacle distance of influence [m]
    repulsive_links: [link1, link2, link2, tool_link]
    repulsive_offsets: [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0]  # link frame [m]
    floating_repulsive: true         # add each link's point closest to an obstacle [bool]
    # Gradient descent.
    step_size: 0.01                  # alpha, step length in joint space [rad]
    goal_tolerance: 0.01             # epsilon, joint-space distance to the goal [rad]
    max_iterations: 5000             # descent iteration limit [count]
    time_limit: 5.0                  # wall-clock planning budget [s]
    random_seed: 0                   # seed of the random-walk escape [int]
    # Time parameterization.
    velocity_scaling: 1.0            # fraction of the URDF velocity limits, in (0, 1] [-]
    acceleration_limit: 2.0          # joint acceleration limit [rad/s^2]
