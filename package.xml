<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- Copyright 2025 The workspace_pf_planner authors -->
<package format="3">
  <name>workspace_pf_planner</name>
  <version>0.1.0</version>
  <description>
    Workspace potential-field motion planner for serial manipulators: attractive and repulsive
    forces on control points mapped to joint space through point Jacobians, gradient descent
    with random-walk escape, collision checking and time parameterization.
  </description>
  <maintainer email="maintainers@users.noreply.workspacepfplanner.example">Workspacepfplanner maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- pip-only: python-fcl, yourdfpy, trimesh, toppra (with scipy) and example-robot-data have
       no rosdep key on every platform. They are pinned in requirements.txt (test tools and OMPL
       in requirements-test.txt) and installed by scripts/setup_venv.sh; the README's
       "Dependencies" section lists them. -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
