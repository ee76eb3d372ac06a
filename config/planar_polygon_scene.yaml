# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Planar polygonal robot (Example 5.3), q = (x [m], y [m], theta [rad]),
# format: docs/SCENE_FORMAT.md. Three obstacles alternate sides of the straight line from
# start to goal, their surfaces 0.35-0.45 m off it, so repulsion deflects the body rather than
# trapping it. Clearances (body box, FCL): start 0.68 m, goal 0.65 m, straight-line motion
# 0.19-0.35 m.
version: 1
robot:
  urdf: planar_polygon.urdf
joints: [x_joint, y_joint, theta_joint]
start: {x_joint: -1.5, y_joint: -1.0, theta_joint: 0.0}
goal: {x_joint: 1.5, y_joint: 1.0, theta_joint: 1.2}
obstacles:
  - {name: pillar, type: cylinder, radius: 0.15, length: 1.0, position: [-0.47, -0.92, 0.0]}
  - {name: ball, type: sphere, radius: 0.2, position: [-0.33, 0.5, 0.0]}
  - name: crate
    type: box
    size: [0.4, 0.4, 1.0]
    position: [1.11, -0.04, 0.0]
    orientation: [0, 0, 0, 1]
