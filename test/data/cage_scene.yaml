# SPDX-License-Identifier: Apache-2.0
# MotionBenchMaker cage_panda scene0001 (converted by benchmarks/mbm_to_scenes.py), format:
# docs/SCENE_FORMAT.md. The goal holds the hand level inside a cage, past its lower front
# bar; the wrist housing sits 1 cm behind that bar. No robot.urdf: the tests give the
# Panda of example-robot-data.
version: 1
joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
start:
  panda_joint1: 0.0
  panda_joint2: -0.785
  panda_joint3: 0.0
  panda_joint4: -2.356
  panda_joint5: 0.0
  panda_joint6: 1.571
  panda_joint7: 0.785
goal:
  panda_joint1: -0.5545218656333819
  panda_joint2: 0.4202507223196937
  panda_joint3: 0.3286814744796756
  panda_joint4: -1.977673518937082
  panda_joint5: 2.8973
  panda_joint6: 2.341192360593145
  panda_joint7: -2.31787312121598
fixed:
  panda_finger_joint1: 0.065
obstacles:
- name: Cube1
  type: box
  size: [0.07, 0.07, 0.07]
  position: [0.7444402652852363, -0.1411031622851692, 0.2599367587044526]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
- name: base
  type: box
  size: [0.7, 0.7, 0.04]
  position: [0.7444402652852363, -0.1411031622851692, 0.1799367587044526]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
- name: side_back
  type: box
  size: [0.04, 0.7, 0.7]
  position: [1.093322261153294, -0.1690558537319761, 0.5399367587044527]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
- name: side_cap
  type: box
  size: [0.65, 0.65, 0.04]
  position: [0.7942805504092445, -0.1450964039204273, 0.8899367587044525]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
- name: side_frontA
  type: box
  size: [0.04, 0.7, 0.04]
  position: [0.3955582694171783, -0.1131504708383623, 0.3399367587044526]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
- name: side_frontB
  type: box
  size: [0.04, 0.7, 0.04]
  position: [0.3955582694171783, -0.1131504708383623, 0.6399367587044525]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
- name: side_left
  type: box
  size: [0.7, 0.04, 0.7]
  position: [0.7164875738384294, -0.4899851581532272, 0.5399367587044527]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
- name: side_right
  type: box
  size: [0.7, 0.04, 0.7]
  position: [0.7723929567320432, 0.2077788335828888, 0.5399367587044527]
  orientation: [0.0, 0.0, -0.03996434360673529, 0.999201106504633]
