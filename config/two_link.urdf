<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- Copyright 2025 The workspace_pf_planner authors -->
<!--
  Planar two-link arm of the textbook's Examples 5.4 / 5.5, moving in the world x-y plane.
  l1 = l2 = 1.0 m; both joints rotate about z. Each link frame sits at its joint, with the
  link extending along its +x axis, so the attractive control points a1, a2 of the text are
  the origins of link2 (the elbow, at l1) and tool_link (the tip, at l1 + l2).
-->
<robot name="two_link">
  <material name="grey">
    <color rgba="0.6 0.6 0.6 1.0"/>
  </material>
  <material name="blue">
    <color rgba="0.2 0.4 0.8 1.0"/>
  </material>
  <material name="orange">
    <color rgba="0.9 0.5 0.1 1.0"/>
  </material>

  <!-- Base: a small pedestal below the plane of motion (z < -0.1). -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.2 0.1"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.2 0.1"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" velocity="1.5" effort="50.0"/>
  </joint>

  <!-- Link 1: l1 = 1.0 m along +x, spans x in [0, 1], cross-section 0.1 x 0.1. -->
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00167" ixy="0" ixz="0" iyy="0.0842" iyz="0" izz="0.0842"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.1 0.1"/>
      </geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.1 0.1"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="1.5" effort="30.0"/>
  </joint>

  <!-- Link 2: l2 = 1.0 m along +x, spans x in [0, 1], cross-section 0.08 x 0.08. -->
  <link name="link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00085" ixy="0" ixz="0" iyy="0.0671" iyz="0" izz="0.0671"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.08 0.08"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.08 0.08"/>
      </geometry>
    </collision>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool_link"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- Tool: the arm's tip (a2 of Example 5.4), a tiny sphere. -->
  <link name="tool_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
    </collision>
  </link>
</robot>
