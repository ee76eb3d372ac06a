# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Robots, parameters and obstacle sets shared by the speed benchmarks.

The two-link arm (config/two_link.urdf), the Panda of example-robot-data (7 joints) and a
14-joint robot made of two Pandas side by side in one URDF (``dual_panda_urdf``): the Panda's
links and joints copied twice with ``left_`` / ``right_`` prefixes under a common ``world``
link, its ``package://`` mesh URIs kept, so it loads with the same package directory.
"""

import copy
import os
import sysconfig
from typing import List, Sequence, Tuple
import xml.etree.ElementTree as ET

import numpy as np

from workspace_pf_planner.collision.shapes import Obstacle
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.model.robot_model import RobotModel
from workspace_pf_planner.scene import load_scene

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(REPO, 'config')
SHARE = os.path.join(sysconfig.get_paths()['purelib'], 'cmeel.prefix', 'share')
PANDA_URDF = os.path.join(SHARE, 'example-robot-data', 'robots', 'panda_description', 'urdf',
                          'panda.urdf')
PANDA_SRDF = os.path.join(SHARE, 'example-robot-data', 'robots', 'panda_description', 'srdf',
                          'panda.srdf')
PANDA_JOINTS = tuple(f'panda_joint{i}' for i in range(1, 8))
PANDA_HELD = {'panda_finger_joint1': 0.04}
DUAL_PREFIXES = ('left_', 'right_')
DUAL_BASE_Y = (0.6, -0.6)  # y of each Panda's base in the world [m]


def dual_panda_urdf(base_y: Sequence[float] = DUAL_BASE_Y) -> str:
    """URDF text of two Pandas (14 arm joints) standing at ``y = base_y`` on a world link.

    Every link, joint, mimic reference and material of the Panda is prefixed with ``left_`` or
    ``right_``; mesh URIs stay as they are (``package://example-robot-data/...``).
    """
    source = ET.parse(PANDA_URDF).getroot()
    robot = ET.Element('robot', {'name': 'dual_panda'})
    ET.SubElement(robot, 'link', {'name': 'world'})
    for prefix, y in zip(DUAL_PREFIXES, base_y):
        for element in source:
            if element.tag not in ('link', 'joint', 'material'):
                continue
            element = copy.deepcopy(element)
            element.set('name', prefix + element.get('name'))
            for tag in ('parent', 'child'):
                for ref in element.iter(tag):
                    ref.set('link', prefix + ref.get('link'))
            for mimic in element.iter('mimic'):
                mimic.set('joint', prefix + mimic.get('joint'))
            for material in element.iter('material'):
                if material is not element and material.get('name'):
                    material.set('name', prefix + material.get('name'))
            robot.append(element)
        mount = ET.SubElement(robot, 'joint', {'name': f'{prefix}mount', 'type': 'fixed'})
        ET.SubElement(mount, 'parent', {'link': 'world'})
        ET.SubElement(mount, 'child', {'link': f'{prefix}panda_link0'})
        ET.SubElement(mount, 'origin', {'xyz': f'0 {y} 0', 'rpy': '0 0 0'})
    return ET.tostring(robot, encoding='unicode')


def panda_model() -> RobotModel:
    """The Panda, its 7 arm joints planned, fingers held open."""
    return RobotModel.from_urdf_file(PANDA_URDF, [SHARE], PANDA_JOINTS, PANDA_HELD)


def panda_params() -> PlannerParameters:
    """config/panda.yaml."""
    return PlannerParameters.from_yaml(os.path.join(CONFIG, 'panda.yaml'))


def two_link_model() -> RobotModel:
    """The planar two-link arm of config/two_link.urdf."""
    return RobotModel.from_urdf_file(os.path.join(CONFIG, 'two_link.urdf'))


def two_link_params() -> PlannerParameters:
    """config/two_link.yaml."""
    return PlannerParameters.from_yaml(os.path.join(CONFIG, 'two_link.yaml'))


def dual_panda_model() -> RobotModel:
    """The 14-joint robot: both arms planned, all four fingers held open."""
    joints = [p + j for p in DUAL_PREFIXES for j in PANDA_JOINTS]
    held = {p + j: v for p in DUAL_PREFIXES for j, v in PANDA_HELD.items()}
    return RobotModel.from_urdf_string(dual_panda_urdf(), [SHARE], planned_joints=joints,
                                       held_positions=held)


def dual_panda_params() -> PlannerParameters:
    """config/panda.yaml with its attractive points copied onto both arms."""
    params = panda_params()
    return params.replace(
        planned_joints=tuple(p + j for p in DUAL_PREFIXES for j in PANDA_JOINTS),
        attractive_links=tuple(p + link for p in DUAL_PREFIXES
                               for link in params.attractive_links),
        attractive_offsets=tuple(params.attractive_offsets) * 2)


def panda_scene() -> Tuple[np.ndarray, np.ndarray, List[Obstacle]]:
    """Start (7,), goal (7,) and the 3 obstacles of config/panda_scene.yaml."""
    scene = load_scene(os.path.join(CONFIG, 'panda_scene.yaml'))
    start = np.array([scene.start[j] for j in PANDA_JOINTS])
    goal = np.array([scene.goal[j] for j in PANDA_JOINTS])
    return start, goal, list(scene.obstacles)


def two_link_scene() -> Tuple[np.ndarray, np.ndarray, List[Obstacle]]:
    """Start (2,), goal (2,) and the obstacles of config/two_link_scene.yaml."""
    scene = load_scene(os.path.join(CONFIG, 'two_link_scene.yaml'))
    names = ('joint1', 'joint2')
    return (np.array([scene.start[j] for j in names]), np.array([scene.goal[j] for j in names]),
            list(scene.obstacles))


def shifted(obstacles: Sequence[Obstacle], offset: Sequence[float], prefix: str
            ) -> List[Obstacle]:
    """Copies of ``obstacles`` moved by ``offset`` [m] and renamed ``prefix + name``."""
    out = []
    for o in obstacles:
        T = o.T_world_obstacle.copy()
        T[:3, 3] += np.asarray(offset, float)
        out.append(Obstacle(prefix + o.name, o.kind, T, o.size, o.radius, o.length,
                            o.mesh_path, o.mesh_scale))
    return out


def near_boxes() -> List[Obstacle]:
    """The Panda demo scene's 3 obstacles plus 7 small boxes within reach but off its path.

    The 7 boxes stand behind and beside the base (x < 0), where the demo motion (tool from
    y < 0 to y > 0 in front, x > 0) passes within a few decimetres.
    """
    _, _, obstacles = panda_scene()
    for i in range(7):
        angle = np.pi / 2 + np.pi * i / 6  # from +y over -x to -y
        position = [0.55 * np.cos(angle) - 0.1, 0.55 * np.sin(angle), 0.15 + 0.08 * i]
        obstacles.append(Obstacle(f'near{i}', 'box', pose_matrix(position),
                                  size=(0.08, 0.08, 0.08)))
    return obstacles


def far_boxes(count: int, seed: int = 1, prefix: str = 'far') -> List[Obstacle]:
    """``count`` 0.1 m boxes 3-8 m from the base: beyond any Panda's reach and influence."""
    rng = np.random.default_rng(seed)
    return [Obstacle(f'{prefix}{i}', 'box', pose_matrix(rng.uniform([3, -5, 0], [8, 5, 2])),
                     size=(0.1, 0.1, 0.1)) for i in range(count)]


def rss_bytes(pid='self') -> int:
    """Resident set size (VmRSS of /proc/<pid>/status) [bytes]."""
    with open(f'/proc/{pid}/status', 'r', encoding='ascii') as stream:
        for line in stream:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f'no VmRSS in /proc/{pid}/status')


def peak_rss_bytes(pid='self') -> int:
    """Peak resident set size (VmHWM of /proc/<pid>/status) [bytes]."""
    with open(f'/proc/{pid}/status', 'r', encoding='ascii') as stream:
        for line in stream:
            if line.startswith('VmHWM:'):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f'no VmHWM in /proc/{pid}/status')
