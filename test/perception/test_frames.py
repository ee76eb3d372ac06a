# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of frames without tf2."""

import numpy as np
import pytest

from workspace_pf_planner.exceptions import InputError
from workspace_pf_planner.model.transforms import pose_matrix
from workspace_pf_planner.perception.frames import FrameTree

QUARTER_Z = [0.0, 0.0, 0.7071068, 0.7071068]


def tree(**changes):
    """Return a tree: base in the world at (1, 0, 0), turned a quarter about z; a camera."""
    arguments = dict(planning_frame='panda_link0', world_frame='world',
                     world_to_planning_frame=[1.0, 0.0, 0.0] + QUARTER_Z,
                     static_frames=['camera_link world 0 0 2 0 0 0 1',
                                    'camera_optical camera_link 0.1 0 0 0 0 0 1',
                                    'wrist_camera panda_hand 0 0 0.05 0 0 0 1'])
    arguments.update(changes)
    return FrameTree.from_parameters(**arguments)


def test_world_points_land_in_the_planning_frame():
    """A point at the world origin is at (0, 1, 0) in a base at (1, 0, 0) turned a quarter."""
    T = tree().T_planning_frame('world')
    np.testing.assert_allclose(T @ [0, 0, 0, 1], [0, 1, 0, 1], atol=1e-6)
    np.testing.assert_allclose(tree().T_planning_frame('panda_link0'), np.eye(4))


def test_static_chains_compose_down_to_the_planning_frame():
    """camera_optical → camera_link → world → planning composes as the transforms multiply."""
    frames = tree()
    T_world_planning = pose_matrix([1.0, 0.0, 0.0], QUARTER_Z)
    T_world_optical = pose_matrix([0.1, 0.0, 2.0])
    expected = np.linalg.inv(T_world_planning) @ T_world_optical
    np.testing.assert_allclose(frames.T_planning_frame('camera_optical'), expected, atol=1e-6)


def test_frames_on_robot_links_use_the_link_pose():
    """A static frame on a robot link is placed by the caller's link pose; unknown is None."""
    frames = tree()
    T_hand = pose_matrix([0.3, 0.0, 0.5])
    T = frames.T_planning_frame('wrist_camera',
                                lambda link: T_hand if link == 'panda_hand' else None)
    np.testing.assert_allclose(T[:3, 3], [0.3, 0.0, 0.55])
    assert frames.T_planning_frame('wrist_camera') is None
    assert frames.T_planning_frame('map') is None


@pytest.mark.parametrize('static, words', [
    (['a b 0 0 0 0 0 0 1', 'b a 0 0 0 0 0 0 1'], 'cycle'),
    (['a world 0 0 0 0 0 0'], 'child parent'),
    (['a world 0 0 x 0 0 0 1'], 'static frame'),
    (['a world 0 0 0 0 0 0 1', 'a world 1 0 0 0 0 0 1'], 'twice'),
    (['world panda_link0 0 0 0 0 0 0 1'], 'planning or world'),
    (['a world 0 0 0 0 0 0 0'], 'quaternion'),
])
def test_bad_static_frames_are_refused(static, words):
    """Cycles, malformed entries, repeated frames and zero quaternions are refused."""
    with pytest.raises(InputError, match=words):
        tree(static_frames=static)


def test_bad_world_pose_is_refused():
    """A world_to_planning_frame that is not seven finite numbers is refused."""
    with pytest.raises(InputError, match='seven finite numbers'):
        tree(world_to_planning_frame=[0.0] * 6)
