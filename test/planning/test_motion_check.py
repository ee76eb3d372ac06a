# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.motion_check: the search's check and the verification."""

import numpy as np

from workspace_pf_planner.geometry import Obstacle, pose_matrix

from .support import two_link_planner_with


def test_rigorous_check_finds_a_plate_the_search_steps_over():
    """Show conservative advancement catches a 2 mm plate between two free configurations."""
    def plate(angle):
        # A thin wall along the ray at ``angle``, 1.2-1.8 m from the base.
        centre = 1.5 * np.array([np.cos(angle), np.sin(angle), 0.0])
        return Obstacle('plate', 'box', pose_matrix(centre, (0, 0, np.sin(angle / 2),
                                                             np.cos(angle / 2))),
                        size=(0.6, 0.002, 1.0))
    planner = two_link_planner_with([plate(0.75)])
    q_a, q_b = np.array([0.6, 0.0]), np.array([0.9, 0.0])
    assert not planner.world.in_collision(q_a) and not planner.world.in_collision(q_b)
    assert planner.world.in_collision(np.array([0.75, 0.0]))
    # Search samples about 20 cm of arm-tip motion apart step over the plate; the
    # verification does not.
    assert planner.motion.search_motion_valid(q_a, q_b, 0.25)
    assert not planner.motion.verified_motion_valid(q_a, q_b, 0.005)
    # With the plate beyond the motion's end, the same motion is verified.
    assert two_link_planner_with([plate(1.2)]).motion.verified_motion_valid(q_a, q_b, 0.005)
