# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of the node's newest-cloud buffer: frames, refusals, replacement, persistence."""

import numpy as np
import pytest

from cloud_helpers import cloud_message
from conftest import PANDA_READY
from workspace_pf_planner.perception.cloud_buffer import CloudBuffer
from workspace_pf_planner.perception.cloud_layer import CloudIntake
from workspace_pf_planner.perception.frames import FrameTree

WALL = np.stack(np.meshgrid(np.linspace(0.5, 0.7, 30), np.linspace(-0.1, 0.1, 30),
                            [0.4]), -1).reshape(-1, 3)


@pytest.fixture(scope='module')
def buffer_parts(panda_model, panda_geometry):
    """Return an intake, frames with a camera in the world, link poses and a link lookup."""
    frames = FrameTree.from_parameters(
        'panda_link0', 'world', [0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 1.0],
        ['camera_link world 0 0 1.0 0 0 0 1', 'wrist_camera panda_hand 0 0 0 0 0 0 1'])
    T_links = panda_model.link_pose_array(np.array(PANDA_READY))
    names = list(panda_model.link_names)

    def index(name):
        return names.index(name) if name in names else None
    return CloudIntake(panda_geometry, 0.02, 0.02), frames, T_links, index


def test_clouds_in_known_frames_are_placed_and_replace_each_other(buffer_parts):
    """A camera-frame cloud lands 0.9 m higher in the planning frame; the next replaces it."""
    intake, frames, T_links, index = buffer_parts
    buffer = CloudBuffer(intake, frames)
    camera = WALL - [0.0, 0.0, 0.9]  # the wall, seen from a camera 0.9 m above the base
    assert buffer.take(cloud_message(camera, frame_id='camera_link'), 0.0, T_links,
                       index) is None
    low, high = buffer.layer(0.0).cell_centres.min(0), buffer.layer(0.0).cell_centres.max(0)
    assert 0.38 <= low[2] <= high[2] <= 0.42
    assert buffer.obstacles(0.0) is buffer.obstacles(1.0)
    assert buffer.take(cloud_message(WALL[:10], frame_id='panda_link0'), 2.0, T_links,
                       index) is None
    assert buffer.layer(2.0).points_in == 10


def test_unknown_frames_and_malformed_clouds_are_refused_keeping_the_layer(buffer_parts):
    """A cloud in an unknown frame or with missing fields is refused; the old layer stays."""
    intake, frames, T_links, index = buffer_parts
    buffer = CloudBuffer(intake, frames)
    assert buffer.take(cloud_message(WALL), 0.0, T_links, index) is None
    reason = buffer.take(cloud_message(WALL, frame_id='map'), 0.0, T_links, index)
    assert 'unknown frame' in reason and "'map'" in reason
    broken = cloud_message(WALL)
    broken.fields = broken.fields[:1]
    assert 'no field' in buffer.take(broken, 0.0, T_links, index)
    assert buffer.layer(0.0).points_in == len(WALL)
    assert buffer.take(cloud_message(WALL, frame_id='wrist_camera'), 0.0, None,
                       index) is not None


def test_persistence_drops_an_old_layer(buffer_parts):
    """With a persistence of 1 s a layer is there at 0.5 s and gone at 1.5 s."""
    intake, frames, T_links, index = buffer_parts
    buffer = CloudBuffer(intake, frames, persistence=1.0)
    buffer.take(cloud_message(WALL), 0.0, T_links, index)
    assert buffer.obstacles(0.5)
    assert buffer.layer(1.5) is None and buffer.obstacles(1.5) == ()
