# SPDX-License-Identifier: Apache-2.0
# MotionBenchMaker bookshelf_small_panda scene0001 (converted by benchmarks/mbm_to_scenes.py)
# as a pick and place: the start is the problem's grasp, the goal its ready pose, and the
# grasped can (Can3, shortened to 11 cm and lifted 2 cm off its board) is held by panda_hand.
# Format: docs/SCENE_FORMAT.md. No robot.urdf: the tests give the Panda of example-robot-data.
version: 1
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6,
  panda_joint7]
start: {panda_joint1: 1.48904932702624, panda_joint2: -0.1466710603206631, panda_joint3: -2.884974659739898,
  panda_joint4: -2.17455683759071, panda_joint5: 2.709922823933047, panda_joint6: 2.353209641613885,
  panda_joint7: 1.06196398075046}
goal: {panda_joint1: 0.0, panda_joint2: -0.785, panda_joint3: 0.0, panda_joint4: -2.356,
  panda_joint5: 0.0, panda_joint6: 1.571, panda_joint7: 0.785}
fixed: {panda_finger_joint1: 0.065}
obstacles:
- name: Can1
  type: cylinder
  radius: 0.03
  length: 0.14
  position: [0.2477726773362563, -1.073506349336661, 0.2979866994332424]
  orientation: [0.0, 0.0, -0.5233762232815127, 0.8521017127688338]
- name: Can2
  type: cylinder
  radius: 0.03
  length: 0.14
  position: [0.7393954056403611, -0.6000555361353568, 0.2979866994332424]
  orientation: [0.0, 0.0, -0.5233762232815127, 0.8521017127688338]
- name: shelf_bottom
  type: box
  size: [1.2, 1.0, 0.04]
  position: [0.5896088862799895, -1.012333107355894, 0.2179866994332423]
  orientation: [0.0, 0.0, -0.5233762232815127, 0.8521017127688338]
- name: shelf_top
  type: box
  size: [1.2, 1.0, 0.04]
  position: [0.5896088862799895, -1.012333107355894, 0.5179866994332424]
  orientation: [0.0, 0.0, -0.5233762232815127, 0.8521017127688338]
- name: side_left
  type: box
  size: [1.2, 0.04, 0.34]
  position: [0.1436391099993291, -1.238410436259474, 0.3679866994332422]
  orientation: [0.0, 0.0, -0.5233762232815127, 0.8521017127688338]
- name: side_right
  type: box
  size: [1.2, 0.04, 0.34]
  position: [1.03557866256065, -0.7862557784523139, 0.3679866994332422]
  orientation: [0.0, 0.0, -0.5233762232815127, 0.8521017127688338]
attached:
- name: Can3
  link: panda_hand
  type: cylinder
  radius: 0.03
  length: 0.11
  position: [0.032852, -0.001815, 0.118723]
  orientation: [0.001666, -0.705018, -0.001378, 0.709186]
