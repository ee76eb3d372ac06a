# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of model.robot_model: forward kinematics, point Jacobians, mimic joints, URDF errors."""

import os

import numpy as np
import pytest
import trimesh
import yourdfpy

from conftest import one_mesh_link_urdf, PANDA_ARM_JOINTS, PANDA_READY, TWO_LINK_URDF
from workspace_pf_planner.exceptions import ResourceError, UnknownJointError, UrdfError
from workspace_pf_planner.model.robot_model import RobotModel

L1 = L2 = 1.0  # link lengths of config/two_link.urdf [m]

# A tree with every joint kind: base -> mount (fixed, tilted) -> turret (continuous about z)
# -> slider (prismatic along x) -> tip (fixed); and a second branch base -> arm (revolute
# about a tilted axis) -> hand (fixed).
TREE_URDF = """<?xml version="1.0"?>
<robot name="tree">
  <link name="base"/>
  <link name="mount"/>
  <link name="turret"/>
  <link name="slider"/>
  <link name="tip"/>
  <link name="arm"/>
  <link name="hand"/>
  <joint name="mount_joint" type="fixed">
    <parent link="base"/><child link="mount"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/>
  </joint>
  <joint name="turret_joint" type="continuous">
    <parent link="mount"/><child link="turret"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="slide_joint" type="prismatic">
    <parent link="turret"/><child link="slider"/>
    <origin xyz="0.3 0 0" rpy="0 0.4 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.5" velocity="0.3" effort="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="slider"/><child link="tip"/>
    <origin xyz="0.05 0.1 -0.02" rpy="0.1 0.2 0.3"/>
  </joint>
  <joint name="arm_joint" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="-0.2 0 0.1" rpy="0.2 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" velocity="1" effort="10"/>
  </joint>
  <joint name="hand_joint" type="fixed">
    <parent link="arm"/><child link="hand"/>
    <origin xyz="0.4 -0.1 0.05" rpy="0 0 0.7"/>
  </joint>
</robot>
"""


def _fd_jacobian(model, q, link, point, h=1e-6):
    """Central finite differences of ``point_position`` (3, n)."""
    columns = []
    for k in range(model.dof):
        dq = np.zeros(model.dof)
        dq[k] = h
        columns.append((model.point_position(q + dq, link, point)
                        - model.point_position(q - dq, link, point)) / (2 * h))
    return np.array(columns).T


# --- the seed's examples ------------------------------------------------------------------

def test_two_link_jacobians_match_example_5_4(two_link_model):
    """Show J_a1 (elbow) and J_a2 (tip) equal the closed forms of Example 5.4."""
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = rng.uniform(two_link_model.lower_limits, two_link_model.upper_limits)
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        s12, c12 = np.sin(q.sum()), np.cos(q.sum())
        J_a1 = two_link_model.point_jacobian(q, 'link2', (0, 0, 0))
        J_a2 = two_link_model.point_jacobian(q, 'tool_link', (0, 0, 0))
        np.testing.assert_allclose(J_a1[:2], [[-L1 * s1, 0.0], [L1 * c1, 0.0]], atol=1e-12)
        np.testing.assert_allclose(
            J_a2[:2], [[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]],
            atol=1e-12)
        np.testing.assert_allclose(J_a1[2], 0.0, atol=1e-12)
        np.testing.assert_allclose(J_a2[2], 0.0, atol=1e-12)
        np.testing.assert_allclose(two_link_model.point_position(q, 'tool_link', (0, 0, 0)),
                                   [L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0], atol=1e-12)


def test_two_link_repulsive_torque_is_sum_of_jacobian_transposes(two_link_model):
    """Show 5.29: F_rep(q) = J_a1ᵀ F1 + J_a2ᵀ F2 with the closed-form Jacobians."""
    q = np.array([0.7, -1.1])
    F1 = np.array([0.3, -0.2, 0.0])
    F2 = np.array([-0.5, 0.4, 0.0])
    s1, c1 = np.sin(q[0]), np.cos(q[0])
    s12, c12 = np.sin(q.sum()), np.cos(q.sum())
    J_a1 = two_link_model.point_jacobian(q, 'link2', (0, 0, 0))
    J_a2 = two_link_model.point_jacobian(q, 'tool_link', (0, 0, 0))
    tau = J_a1.T @ F1 + J_a2.T @ F2
    expected = np.array([
        -L1 * s1 * F1[0] + L1 * c1 * F1[1]
        + (-L1 * s1 - L2 * s12) * F2[0] + (L1 * c1 + L2 * c12) * F2[1],
        -L2 * s12 * F2[0] + L2 * c12 * F2[1]])
    np.testing.assert_allclose(tau, expected, atol=1e-12)
    # 5.27: the second joint does not move a1.
    assert tau[1] == pytest.approx(J_a2[:, 1] @ F2)


def test_polygon_jacobian_matches_example_5_3(polygon_model):
    """Show the vertex Jacobian of the planar polygon equals Example 5.3's closed form."""
    rng = np.random.default_rng(0)
    assert polygon_model.joint_names == ('x_joint', 'y_joint', 'theta_joint')
    for a_x, a_y in ((0.2, 0.1), (-0.2, 0.1), (-0.2, -0.1), (0.2, -0.1)):
        q = rng.uniform([-2, -2, -3], [2, 2, 3])
        x, y, theta = q
        s, c = np.sin(theta), np.cos(theta)
        J = polygon_model.point_jacobian(q, 'body', (a_x, a_y, 0.0))
        np.testing.assert_allclose(
            J[:2], [[1, 0, -a_x * s - a_y * c], [0, 1, a_x * c - a_y * s]], atol=1e-12)
        np.testing.assert_allclose(
            polygon_model.point_position(q, 'body', (a_x, a_y, 0.0)),
            [x + a_x * c - a_y * s, y + a_x * s + a_y * c, 0.0], atol=1e-12)


def test_polygon_theta_torque_is_moment_about_origin(polygon_model):
    """Show τ_θ = (Jᵀ F)[2] is the torque (r × F)_z of a vertex force about the robot origin."""
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform([-2, -2, -3], [2, 2, 3])
        vertex = (0.2, -0.1, 0.0)
        F = np.append(rng.normal(size=2), 0.0)
        tau = polygon_model.point_jacobian(q, 'body', vertex).T @ F
        r = polygon_model.point_position(q, 'body', vertex) - np.array([q[0], q[1], 0.0])
        assert tau[2] == pytest.approx(np.cross(r, F)[2], abs=1e-12)
        np.testing.assert_allclose(tau[:2], F[:2], atol=1e-12)


def test_opposite_forces_at_opposite_corners_give_pure_torque(polygon_model):
    """Show Fig. 5.7: forces summing to zero in the workspace still give τ_θ ≠ 0."""
    q = np.array([0.3, -0.4, 0.6])
    F = np.array([0.0, 1.0, 0.0])
    corner_a, corner_b = (0.2, 0.1, 0.0), (-0.2, -0.1, 0.0)
    tau = (polygon_model.point_jacobian(q, 'body', corner_a).T @ F
           + polygon_model.point_jacobian(q, 'body', corner_b).T @ -F)
    np.testing.assert_allclose(F + -F, 0.0)
    np.testing.assert_allclose(tau[:2], 0.0, atol=1e-12)
    # r_a - r_b = 2 R(θ) (0.2, 0.1); torque = ((r_a - r_b) × F)_z.
    diff = 2 * np.array([0.2 * np.cos(0.6) - 0.1 * np.sin(0.6),
                         0.2 * np.sin(0.6) + 0.1 * np.cos(0.6)])
    assert tau[2] == pytest.approx(diff[0] * F[1] - diff[1] * F[0], abs=1e-12)
    assert abs(tau[2]) > 0.1


# --- finite differences -------------------------------------------------------------------

def test_two_link_jacobian_matches_finite_differences(two_link_model):
    """Show point Jacobians of points off the link origins match central differences."""
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = rng.uniform(two_link_model.lower_limits, two_link_model.upper_limits)
        for link in ('link1', 'link2', 'tool_link'):
            point = rng.normal(size=3) * 0.3
            np.testing.assert_allclose(two_link_model.point_jacobian(q, link, point),
                                       _fd_jacobian(two_link_model, q, link, point),
                                       atol=1e-8)


def test_panda_jacobian_matches_finite_differences(panda_model):
    """Show the Panda's point Jacobians of every link match central differences."""
    rng = np.random.default_rng(0)
    low, high = panda_model.sampling_bounds()
    for _ in range(5):
        q = rng.uniform(low, high)
        for link in ('panda_link2', 'panda_link4', 'panda_link7', 'panda_hand_tcp',
                     'panda_leftfinger', 'panda_rightfinger'):
            point = rng.normal(size=3) * 0.1
            J = panda_model.point_jacobian(q, link, point)
            assert J.shape == (3, 7)
            np.testing.assert_allclose(J, _fd_jacobian(panda_model, q, link, point),
                                       atol=1e-8)


def test_panda_link0_and_link1_origin_do_not_move(panda_model):
    """Show columns are zero for joints that do not move a point (the base, joint 1's axis)."""
    q = np.array(PANDA_READY)
    np.testing.assert_allclose(panda_model.point_jacobian(q, 'panda_link0', (0.1, 0.2, 0.3)),
                               0.0, atol=1e-15)
    J = panda_model.point_jacobian(q, 'panda_link3', (0, 0, 0))
    np.testing.assert_allclose(J[:, 2:], 0.0, atol=1e-12)


def test_points_jacobians_batches_point_jacobian(panda_model):
    """Show the batched Jacobian equals the one-point Jacobian for each point."""
    rng = np.random.default_rng(0)
    q = rng.uniform(*panda_model.sampling_bounds())
    links = ['panda_link3', 'panda_link6', 'panda_hand']
    points = rng.normal(size=(3, 3)) * 0.1
    p_world = np.array([panda_model.point_position(q, link, p) for link, p in zip(links,
                                                                                  points)])
    indices = np.array([panda_model.link_index(link) for link in links])
    J = panda_model.points_jacobians(q, indices, p_world)
    assert J.shape == (3, 3, 7)
    for k, (link, point) in enumerate(zip(links, points)):
        np.testing.assert_allclose(J[k], panda_model.point_jacobian(q, link, point),
                                   atol=1e-14)


# --- structure ----------------------------------------------------------------------------

def test_link_transforms_keys_and_shapes(panda_model, panda_urdf):
    """Show link_transforms gives one rigid 4x4 transform per URDF link, the root at identity."""
    T = panda_model.link_transforms(np.array(PANDA_READY))
    urdf = yourdfpy.URDF.load(panda_urdf, build_scene_graph=False, load_meshes=False)
    assert set(T) == {link.name for link in urdf.robot.links}
    for name, pose in T.items():
        assert pose.shape == (4, 4), name
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(pose[3], [0, 0, 0, 1])
    np.testing.assert_allclose(T[panda_model.root_link], np.eye(4))
    assert panda_model.link_pose_array(np.array(PANDA_READY)).shape == (len(T), 4, 4)


def test_panda_forward_kinematics_matches_yourdfpy(panda_model, panda_urdf):
    """Show link poses agree with yourdfpy's own forward kinematics at random configurations."""
    urdf = yourdfpy.URDF.load(panda_urdf, build_scene_graph=True, load_meshes=False)
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = rng.uniform(*panda_model.sampling_bounds())
        values = panda_model.variable_values(q)
        urdf.update_cfg({name: values[name] for name in urdf.actuated_joint_names})
        T = panda_model.link_transforms(q)
        for link in ('panda_link4', 'panda_hand_tcp', 'panda_leftfinger',
                     'panda_rightfinger'):
            np.testing.assert_allclose(T[link], urdf.get_transform(link, 'panda_link0'),
                                       atol=1e-10)


def test_mimic_finger_follows_master(panda_model, panda_urdf, panda_share):
    """Show panda_finger_joint2 follows finger 1, held or planned, and both fingers open."""
    q = np.array(PANDA_READY)
    values = panda_model.variable_values(q)
    assert values['panda_finger_joint1'] == pytest.approx(0.04)
    assert values['panda_finger_joint2'] == pytest.approx(0.04)
    assert 'panda_finger_joint2' not in panda_model.joint_names
    T = panda_model.link_transforms(q)
    gap = np.linalg.norm(T['panda_leftfinger'][:3, 3] - T['panda_rightfinger'][:3, 3])
    assert gap == pytest.approx(0.08, abs=1e-9)
    fingers = RobotModel.from_urdf_file(panda_urdf, [panda_share],
                                        planned_joints=PANDA_ARM_JOINTS
                                        + ('panda_finger_joint1',))
    q8 = np.append(q, 0.01)
    assert fingers.variable_values(q8)['panda_finger_joint2'] == pytest.approx(0.01)
    # Moving the master moves the mimic's finger: its Jacobian column is not zero.
    J = fingers.point_jacobian(q8, 'panda_rightfinger', (0, 0, 0))
    assert np.linalg.norm(J[:, 7]) == pytest.approx(1.0)
    np.testing.assert_allclose(J, _fd_jacobian(fingers, q8, 'panda_rightfinger', (0, 0, 0)),
                               atol=1e-8)
    with pytest.raises(UnknownJointError, match='panda_finger_joint2'):
        fingers.with_joints(['panda_finger_joint2'])


def test_default_planned_joints_skip_mimic_and_fixed(panda_urdf, panda_share):
    """Show the default planned joints are the actuated non-mimic joints, in tree order."""
    model = RobotModel.from_urdf_file(panda_urdf, [panda_share])
    assert model.joint_names == PANDA_ARM_JOINTS + ('panda_finger_joint1',)
    assert model.dof == 8


def test_tree_urdf_forward_kinematics_and_jacobians():
    """Show FK matches yourdfpy and Jacobians match differences on a two-branch URDF."""
    import io
    model = RobotModel.from_urdf_string(TREE_URDF)
    assert model.joint_names == ('turret_joint', 'slide_joint', 'arm_joint')
    assert model.lower_limits[0] == -np.inf and model.upper_limits[0] == np.inf
    assert model.velocity_limits[0] == pytest.approx(0.5)  # no <limit>: the safe default
    urdf = yourdfpy.URDF.load(io.BytesIO(TREE_URDF.encode()), build_scene_graph=True,
                              load_meshes=False)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform([-6, -0.2, -2], [6, 0.5, 2])
        urdf.update_cfg(dict(zip(model.joint_names, q)))
        T = model.link_transforms(q)
        for link in ('mount', 'turret', 'slider', 'tip', 'arm', 'hand'):
            np.testing.assert_allclose(T[link], urdf.get_transform(link, 'base'), atol=1e-10)
        for link in ('tip', 'slider', 'hand'):
            point = rng.normal(size=3) * 0.2
            np.testing.assert_allclose(model.point_jacobian(q, link, point),
                                       _fd_jacobian(model, q, link, point), atol=1e-8)
    q = np.array([0.4, 0.3, -0.7])
    # Branches are independent: the arm joint does not move the tip, nor the turret the hand.
    J_tip = model.point_jacobian(q, 'tip', (0, 0, 0))
    J_hand = model.point_jacobian(q, 'hand', (0, 0, 0))
    np.testing.assert_allclose(J_tip[:, 2], 0.0, atol=1e-15)
    np.testing.assert_allclose(J_hand[:, :2], 0.0, atol=1e-15)
    # The prismatic column is the slide axis in the world frame, a unit vector.
    T = model.link_transforms(q)
    np.testing.assert_allclose(J_tip[:, 1], T['slider'][:3, 0], atol=1e-12)


def test_within_limits_and_configuration(two_link_model):
    """Show limits are inclusive and named positions map to planned-joint order."""
    q = two_link_model.configuration({'joint2': -0.4, 'joint1': 1.2})
    np.testing.assert_allclose(q, [1.2, -0.4])
    assert two_link_model.within_limits(np.array([3.1, -2.9]))
    assert not two_link_model.within_limits(np.array([3.1 + 1e-6, 0.0]))
    with pytest.raises(UnknownJointError, match='joint3'):
        two_link_model.configuration({'joint1': 0.0, 'joint2': 0.0, 'joint3': 0.0})
    with pytest.raises(UnknownJointError, match='joint2'):
        two_link_model.configuration({'joint1': 0.0})


# --- errors -------------------------------------------------------------------------------

def test_unknown_planned_joint_is_named():
    """Show an unknown planned joint raises UnknownJointError naming it."""
    with pytest.raises(UnknownJointError, match='elbow_joint'):
        RobotModel.from_urdf_file(TWO_LINK_URDF, planned_joints=['joint1', 'elbow_joint'])
    with pytest.raises(UnknownJointError, match='wrist'):
        RobotModel.from_urdf_file(TWO_LINK_URDF, held_positions={'wrist': 0.0})


def test_malformed_xml_raises_urdf_error():
    """Show malformed XML and a non-URDF text raise UrdfError, not a parser exception."""
    with pytest.raises(UrdfError):
        RobotModel.from_urdf_string('<robot name="x"><link name="a"></robot>')
    with pytest.raises(UrdfError):
        RobotModel.from_urdf_string('not xml at all')
    with pytest.raises(UrdfError, match='does not exist'):
        RobotModel.from_urdf_file('/nonexistent/robot.urdf')


def test_two_roots_raise_urdf_error():
    """Show a description with two unconnected links is rejected."""
    text = '<robot name="x"><link name="a"/><link name="b"/></robot>'
    with pytest.raises(UrdfError, match='root'):
        RobotModel.from_urdf_string(text)


def test_unresolvable_package_mesh_names_the_uri(tmp_path):
    """Show a package:// mesh that no package path holds raises ResourceError naming it."""
    uri = 'package://no_such_pkg/meshes/part.stl'
    with pytest.raises(ResourceError, match='no_such_pkg/meshes/part.stl'):
        RobotModel.from_urdf_string(one_mesh_link_urdf(uri), package_paths=[str(tmp_path)])


def test_package_mesh_resolves_through_package_path(tmp_path):
    """Show package://pkg/... resolves under a user package path (share dir or package dir)."""
    mesh_dir = tmp_path / 'share' / 'my_pkg' / 'meshes'
    mesh_dir.mkdir(parents=True)
    trimesh.creation.box((0.1, 0.1, 0.1)).export(str(mesh_dir / 'cube.stl'))
    expected = str(mesh_dir / 'cube.stl')
    uri = 'package://my_pkg/meshes/cube.stl'
    model = RobotModel.from_urdf_string(one_mesh_link_urdf(uri),
                                        package_paths=[str(tmp_path / 'share')])
    (element,) = model.collision_elements
    assert element.kind == 'mesh' and element.link == 'body'
    assert os.path.samefile(element.mesh_path, expected)
    model = RobotModel.from_urdf_string(one_mesh_link_urdf(uri), package_paths=[
        str(tmp_path / 'share' / 'my_pkg')])
    assert os.path.samefile(model.collision_elements[0].mesh_path, expected)


def test_relative_mesh_resolves_against_urdf_directory(tmp_path):
    """Show a plain relative mesh path is relative to the URDF file's directory."""
    (tmp_path / 'meshes').mkdir()
    trimesh.creation.box((0.1, 0.1, 0.1)).export(str(tmp_path / 'meshes' / 'cube.stl'))
    urdf = tmp_path / 'robot.urdf'
    urdf.write_text(one_mesh_link_urdf('meshes/cube.stl'))
    model = RobotModel.from_urdf_file(str(urdf))
    assert os.path.samefile(model.collision_elements[0].mesh_path,
                            str(tmp_path / 'meshes' / 'cube.stl'))


def test_axis_lever_arms_bound_sphere_speeds(panda_model):
    """Show |q̇| @ lever arms bounds sphere centre speeds, tightly for single joints.

    Also at several configurations in one batch: the same as one at a time.
    """
    rng = np.random.default_rng(5)
    links = np.array([panda_model.link_index('panda_link4'), panda_model.link_index('panda_hand')])
    radii = np.array([0.05, 0.1])
    for _ in range(20):
        q = rng.uniform(panda_model.lower_limits, panda_model.upper_limits)
        T = panda_model.link_pose_array(q)
        centres = T[links, :3, 3] + T[links, :3, :3] @ np.array([0.02, 0.01, 0.03])
        levers = panda_model.axis_lever_arms(q[None], links, centres[None], radii)[0]
        J = panda_model.points_jacobians(q, links, centres)
        velocity = rng.normal(size=7)
        speed = np.linalg.norm(J @ velocity, axis=1)
        assert np.all(speed + radii * 0.0 <= levers @ np.abs(velocity) + 1e-12)
        # One joint at a time: the centre's speed is its distance from the axis.
        moved = levers > 0.0
        np.testing.assert_allclose((np.linalg.norm(J, axis=1) + radii[:, None])[moved],
                                   levers[moved], atol=1e-12)
    hand = panda_model.axis_lever_arms(q[None], links[1:], centres[None, 1:], radii[1:])
    assert np.all(hand > 0.0)  # every arm joint moves the hand
    assert np.count_nonzero(levers[0]) == 4  # joints 1-4 move link 4
    Q = rng.uniform(panda_model.lower_limits, panda_model.upper_limits, (5, 7))
    poses = panda_model.link_pose_batch(Q)
    centres = poses[:, links][..., :3, 3]
    batch = panda_model.axis_lever_arms(Q, links, centres, radii)
    for k in range(len(Q)):
        np.testing.assert_allclose(batch[k], panda_model.axis_lever_arms(
            Q[k:k + 1], links, centres[k:k + 1], radii)[0], atol=1e-12)
