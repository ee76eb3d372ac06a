# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
#
# Planner parameters for the Universal Robots UR5 of the PyPI package example-robot-data:
#   <site-packages>/cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
# (its meshes use package://example-robot-data/..., resolved from
#  <site-packages>/cmeel.prefix/share). ROS 2 form, the same parameters as config/panda.yaml;
# gains and limits are the Panda's. Problems: benchmarks/generate_problems.py --robot ur5.
# ROS cannot infer the type of an empty list, so list parameters that would be empty
# ([] = use the default) are left out and their defaults apply:
#   attractive_gains    -> attractive_gain for every attractive point
#   influence_override_names / influence_override_distances -> influence_distance everywhere
#   repulsive_links / repulsive_offsets -> the default repulsive points (link frame origins)
# urdf_path is left out: the site-packages location differs per install; pass it on the
# command line, in the scene file, or as a parameter override.
/**:
  ros__parameters:
    # The six arm joints.
    planned_joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint,
                     wrist_2_joint, wrist_3_joint]
    # Attractive control points: origins of the elbow's and the three wrist joints' child
    # links and of the tool frame, plus two points 0.1 m along tool0's x and y axes that pin
    # the tool orientation.
    attractive_gain: 1.0             # zeta, attractive gain per point [N/m]
    attractive_links: [forearm_link, wrist_1_link, wrist_2_link, wrist_3_link,
                       tool0, tool0, tool0]
    attractive_offsets: [0.0, 0.0, 0.0,    # forearm_link origin (elbow), link frame [m]
                         0.0, 0.0, 0.0,    # wrist_1_link origin
                         0.0, 0.0, 0.0,    # wrist_2_link origin
                         0.0, 0.0, 0.0,    # wrist_3_link origin
                         0.0, 0.0, 0.0,    # tool0 origin
                         0.1, 0.0, 0.0,    # 0.1 m along tool0 x
                         0.0, 0.1, 0.0]    # 0.1 m along tool0 y
    switch_distance: 0.1             # d, quadratic-to-conic switch distance [m]
    repulsive_gain: 0.0001           # eta, repulsive gain [N m]
    influence_distance: 0.05         # rho0, obstacle distance of influence [m]
    floating_repulsive: true         # add each link's point closest to an obstacle [bool]
    # Gradient descent.
    joint_attraction_gain: 0.1       # pull toward the goal configuration in joint space
    step_size: 0.02                  # alpha, step length in joint space [rad]
    goal_tolerance: 0.01             # epsilon, joint-space distance to the goal [rad]
    max_iterations: 3000             # descent iteration limit [count]
    time_limit: 2.0                  # wall-clock planning budget [s]
    random_seed: 0                   # seed of the random-walk escape [int]
    goal_retreat_distance: 0.3       # escape trees back the tool out (or lift it) [m]
    # Time parameterization.
    velocity_scaling: 0.5            # fraction of the URDF velocity limits, in (0, 1] [-]
    acceleration_limit: 2.0          # joint acceleration limit [rad/s^2]
