# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
#
# The demo's default scene: the two-link planar arm (config/two_link.urdf) where the straight
# joint-space motion collides, so the potential field has to bend it. Same start and goal as
# two_link_scene.yaml; the ball sits on the path the tip sweeps at about half way, so link2
# must fold past it (parameters: config/two_link.yaml). Obstacles span z in [-0.5, 0.5], in
# the plane of motion.
version: 1
robot:
  urdf: two_link.urdf
joints: [joint1, joint2]
start: {joint1: 0.0, joint2: 0.0}
goal: {joint1: 1.6, joint2: -0.6}
obstacles:
  # On the straight motion's sweep of link2; the fold around it stays inside the tip's reach.
  - {name: ball, type: sphere, radius: 0.2, position: [1.7, 1.0, 0.0]}
  # Below the stretched arm at the start; the motion moves away from it.
  - name: block
    type: box
    size: [0.3, 0.3, 1.0]
    position: [1.5, -0.35, 0.0]
    orientation: [0, 0, 0, 1]
