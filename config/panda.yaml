# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Planner parameters for the Franka Emika Panda of the PyPI package example-robot-data:
#   <site-packages>/cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf
# (its meshes use package://example-robot-data/..., resolved from
#  <site-packages>/cmeel.prefix/share). ROS 2 form.
# ROS cannot infer the type of an empty list, so list parameters that would be empty
# ([] = use the default) are left out and their defaults apply:
#   attractive_gains    -> attractive_gain for every attractive point
#   influence_override_names / influence_override_distances -> influence_distance everywhere
#   repulsive_links / repulsive_offsets -> the default repulsive points (link frame origins)
# urdf_path is left out: the site-packages location differs per install; pass it on the
# command line, in the scene file, or as a parameter override.
/**:
  ros__parameters:
    # The arm only; the finger joints are not planned.
    planned_joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5,
                     panda_joint6, panda_joint7]
    # Attractive control points: origins of links 3, 4, 5, 7 and of the TCP, plus two points
    # 0.1 m along the TCP's x and y axes that pin the tool orientation.
    attractive_gain: 1.0             # zeta, attractive gain per point [N/m]
    attractive_links: [panda_link3, panda_link4, panda_link5, panda_link7,
                       panda_hand_tcp, panda_hand_tcp, panda_hand_tcp]
    attractive_offsets: [0.0, 0.0, 0.0,    # panda_link3 origin, link frame [m]
                         0.0, 0.0, 0.0,    # panda_link4 origin
                         0.0, 0.0, 0.0,    # panda_link5 origin
                         0.0, 0.0, 0.0,    # panda_link7 origin
                         0.0, 0.0, 0.0,    # TCP origin
                         0.1, 0.0, 0.0,    # 0.1 m along TCP x
                         0.0, 0.1, 0.0]    # 0.1 m along TCP y
    switch_distance: 0.1             # d, quadratic-to-conic switch distance [m]
    repulsive_gain: 0.0001           # eta, repulsive gain [N m]
    influence_distance: 0.05         # rho0, obstacle distance of influence [m]
    floating_repulsive: true         # add each link's point closest to an obstacle [bool]
    # Gradient descent.
    joint_attraction_gain: 0.1       # pull toward the goal configuration in joint space
    step_size: 0.05                  # alpha, step length in joint space [rad]
    goal_tolerance: 0.01             # epsilon, joint-space distance to the goal [rad]
    max_iterations: 3000             # descent iteration limit [count]
    time_limit: 2.0                  # wall-clock planning budget [s]
    random_seed: 0                   # seed of the random-walk escape [int]
    goal_retreat_distance: 0.3       # escape trees back the tool out (or lift it) [m]
    # Time parameterization.
    velocity_scaling: 0.5            # fraction of the URDF velocity limits, in (0, 1] [-]
    acceleration_limit: 2.0          # joint acceleration limit [rad/s^2]
