# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Two-link planar arm (Examples 5.4 / 5.5), format: docs/SCENE_FORMAT.md.
# Start: arm stretched along +x; goal: elbow up and left. Obstacles span z in [-0.5, 0.5],
# so they are in the plane of motion. Clearances (link boxes, FCL):
#   start 0.16 m (link2 to block), goal 1.16 m (link2 to ball); the straight joint-space
#   motion passes within 0.06 m of the ball (tip, at about half way), so repulsion must bend it.
version: 1
robot:
  urdf: two_link.urdf
joints: [joint1, joint2]
start: {joint1: 0.0, joint2: 0.0}
goal: {joint1: 1.6, joint2: -0.6}
obstacles:
  # Just outside the tip's reach (2.21 m from the base) where the tip passes mid-motion.
  - {name: ball, type: sphere, radius: 0.15, position: [1.76, 1.33, 0.0]}
  # Below the stretched arm at the start; the motion moves away from it.
  - name: block
    type: box
    size: [0.3, 0.3, 1.0]
    position: [1.5, -0.35, 0.0]
    orientation: [0, 0, 0, 1]
