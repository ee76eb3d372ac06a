# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.control_points: where the attractive points sit."""

import numpy as np

from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.planning.control_points import attractive_control_points


def test_default_attractive_points_are_moving_link_origins(two_link_model):
    """Show the default attractive points are link2 and tool_link origins (not link1's)."""
    points = attractive_control_points(two_link_model, PlannerParameters())
    names = [two_link_model.link_names[i] for i in points.links]
    assert names == ['link2', 'tool_link']
    np.testing.assert_allclose(points.points, 0.0)
