# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.result: the status words stay the strings results are read by."""

import json

import numpy as np

from workspace_pf_planner.planning.result import PlanResult, Status


def test_status_is_its_word_in_comparisons_text_and_json():
    """Show a Status compares, formats and serializes as its word."""
    assert Status.REACHED == 'reached' and Status('local_minimum') is Status.LOCAL_MINIMUM
    assert f'{Status.TIMEOUT}' == 'timeout' and str(Status.PREEMPTED) == 'preempted'
    assert json.dumps({'status': Status.GOAL_IN_COLLISION}) == '{"status": "goal_in_collision"}'


def test_reached_is_the_reached_status():
    """Show PlanResult.reached holds for the reached status only."""
    path = np.zeros((1, 2))
    assert PlanResult(Status.REACHED, '', ('a', 'b'), path).reached
    assert not PlanResult(Status.TIMEOUT, '', ('a', 'b'), path).reached
