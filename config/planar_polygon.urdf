<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- Copyright 2025 The workspace_pf_planner authors -->
<!--
  Planar polygonal robot of the textbook's Example 5.3, q = (x, y, theta): two prismatic
  joints along world x and y, then a revolute joint about z. The rectangle body is
  0.4 m x 0.2 m (0.1 m thick), centred at its frame origin, so its vertices in the body frame
  are (+-0.2, +-0.1, 0). x_link and y_link are massless, geometry-free intermediate links.
-->
<robot name="planar_polygon">
  <material name="grey">
    <color rgba="0.6 0.6 0.6 1.0"/>
  </material>
  <material name="green">
    <color rgba="0.2 0.7 0.3 1.0"/>
  </material>

  <link name="base_link"/>

  <joint name="x_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.0" upper="3.0" velocity="0.5" effort="100.0"/>
  </joint>

  <link name="x_link"/>

  <joint name="y_joint" type="prismatic">
    <parent link="x_link"/>
    <child link="y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" velocity="0.5" effort="100.0"/>
  </joint>

  <link name="y_link"/>

  <joint name="theta_joint" type="revolute">
    <parent link="y_link"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" velocity="1.0" effort="20.0"/>
  </joint>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00417" ixy="0" ixz="0" iyy="0.01417" iyz="0" izz="0.01667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.4 0.2 0.1"/>
      </geometry>
      <material name="green"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.4 0.2 0.1"/>
      </geometry>
    </collision>
  </link>
</robot>
