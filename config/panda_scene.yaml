# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
#
# Franka Emika Panda (example-robot-data's panda.urdf), format: docs/SCENE_FORMAT.md.
# No robot.urdf here: its site-packages location differs per install; the demo and the offline
# command are given it (workspace-pf-plan config/panda_scene.yaml --urdf .../panda.urdf
# --package-path .../cmeel.prefix/share --params config/panda.yaml).
# The arm swings its tool from the right (y < 0) to the left (y > 0) over a table; a post in
# front of the base blocks the straight joint-space motion (it collides at 30-60 % of the way),
# so the repulsion must carry the arm over or around it. A shelf hangs above.
version: 1
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6,
         panda_joint7]
start: {panda_joint1: -0.8, panda_joint2: 0.3, panda_joint3: 0.0, panda_joint4: -1.9,
        panda_joint5: 0.0, panda_joint6: 2.2, panda_joint7: 0.785}
goal: {panda_joint1: 0.8, panda_joint2: 0.3, panda_joint3: 0.0, panda_joint4: -1.9,
       panda_joint5: 0.0, panda_joint6: 2.2, panda_joint7: 0.785}
fixed: {panda_finger_joint1: 0.02}
obstacles:
  - {name: table, type: box, size: [1.2, 1.2, 0.04], position: [0.5, 0.0, -0.08]}
  - {name: post, type: box, size: [0.1, 0.1, 0.5], position: [0.6, 0.0, 0.2]}
  - {name: shelf, type: box, size: [0.3, 0.3, 0.02], position: [0.45, 0.0, 0.75]}
