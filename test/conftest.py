# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Shared fixtures: the seed's robots from config/ and the Panda of example-robot-data."""

import os
import sysconfig

import pytest
import yaml

from workspace_pf_planner.model.robot_model import RobotModel

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG_DIR = os.path.join(REPO_ROOT, 'config')
TWO_LINK_URDF = os.path.join(CONFIG_DIR, 'two_link.urdf')
POLYGON_URDF = os.path.join(CONFIG_DIR, 'planar_polygon.urdf')
# example-robot-data (a PyPI package) installs its ROS share tree under cmeel.prefix.
PANDA_SHARE = os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix', 'share')
PANDA_URDF = os.path.join(PANDA_SHARE, 'example-robot-data', 'robots', 'panda_description',
                          'urdf', 'panda.urdf')
PANDA_ARM_JOINTS = tuple(f'panda_joint{i}' for i in range(1, 8))
# A comfortable, collision-free Panda configuration (the usual "ready" pose) [rad].
PANDA_READY = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)


def write_yaml(tmp_path, document, name='scene.yaml') -> str:
    """Write ``document`` as YAML into ``tmp_path``; returns the file's path."""
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document))
    return str(path)


def two_link_scene(ball_position, **changes) -> dict:
    """Return a two-link scene document (SCENE_FORMAT) with one 0.1 m ball.

    ``changes`` replace top-level keys.
    """
    document = {'version': 1, 'robot': {'urdf': TWO_LINK_URDF}, 'joints': ['joint1', 'joint2'],
                'start': {'joint1': 0.0, 'joint2': 0.0}, 'goal': {'joint1': 1.2, 'joint2': -0.4},
                'obstacles': [{'name': 'ball', 'type': 'sphere', 'radius': 0.1,
                               'position': list(ball_position)}]}
    document.update(changes)
    return document


def one_mesh_link_urdf(uri: str) -> str:
    """Return the URDF of one revolute link 'body' (about z, ±1 rad) with a mesh collision."""
    return f"""<?xml version="1.0"?>
<robot name="meshy">
  <link name="base"/>
  <link name="body">
    <collision><geometry><mesh filename="{uri}"/></geometry></collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="body"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
"""


def config_path(name: str) -> str:
    """Return the absolute path of a file in config/."""
    return os.path.join(CONFIG_DIR, name)


@pytest.fixture(scope='session')
def panda_share() -> str:
    """Return the directory that holds the example-robot-data package (a package path)."""
    assert os.path.isfile(PANDA_URDF), f'example-robot-data is not installed: {PANDA_URDF}'
    return PANDA_SHARE


@pytest.fixture(scope='session')
def panda_urdf(panda_share) -> str:
    """Return the path of the Panda URDF."""
    return PANDA_URDF


@pytest.fixture(scope='session')
def panda_model(panda_urdf, panda_share) -> RobotModel:
    """Load the Panda with its seven arm joints planned and the fingers held open at 0.04 m."""
    return RobotModel.from_urdf_file(panda_urdf, [panda_share], planned_joints=PANDA_ARM_JOINTS,
                                     held_positions={'panda_finger_joint1': 0.04})


@pytest.fixture(scope='session')
def two_link_model() -> RobotModel:
    """Load the two-link planar arm of Examples 5.4 / 5.5 (l1 = l2 = 1 m)."""
    return RobotModel.from_urdf_file(TWO_LINK_URDF)


@pytest.fixture(scope='session')
def polygon_model() -> RobotModel:
    """Load the planar polygonal robot of Example 5.3, q = (x, y, θ)."""
    return RobotModel.from_urdf_file(POLYGON_URDF)


@pytest.fixture(scope='module')
def two_link_geometry(two_link_model):
    """Build the two-link arm's collision geometry once per test module."""
    from workspace_pf_planner.collision.robot_geometry import RobotGeometry
    return RobotGeometry(two_link_model)


@pytest.fixture(scope='module')
def panda_geometry(panda_model):
    """Build the Panda's collision geometry once per test module."""
    from workspace_pf_planner.collision.robot_geometry import RobotGeometry
    return RobotGeometry(panda_model)


def legacy_stop_messages(joint_names, positions, stamp):
    """Return the two stops the node published up to version 0.1.0, which a JTC refuses.

    An empty trajectory, and a one-point hold at ``positions`` with time_from_start 0 and
    header.stamp ``stamp``; kept so that the emulator's tests show both are refused.
    """
    from std_msgs.msg import Header
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    empty = JointTrajectory(header=Header(stamp=stamp, frame_id='base'),
                            joint_names=list(joint_names))
    hold = JointTrajectory(header=Header(stamp=stamp, frame_id='base'),
                           joint_names=list(joint_names))
    hold.points = [JointTrajectoryPoint(positions=[float(x) for x in positions],
                                        velocities=[0.0] * len(joint_names))]
    return empty, hold
