# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The planning geometry's cache: its key, its reuse, and the sampled pairs' reuse rule."""

import pytest

from workspace_pf_planner.params import PlannerParameters
from workspace_pf_planner.supervisor.geometry_cache import (geometry_key, GeometryCache,
                                                            HELD_TOLERANCE,
                                                            PAIR_REUSE_TOLERANCE)
from workspace_pf_planner.supervisor.goals import Goal


def _goal(model, joint2, planned=('joint1',), disabled=frozenset(), version=1):
    params = PlannerParameters.from_mapping({'planned_joints': planned})
    return Goal(0, {}, {'joint1': 0.0, 'joint2': joint2}, (), params, model, version, 1,
                disabled_pairs=disabled)


def test_key_holds_the_unplanned_joints_at_their_state(two_link_model):
    """Show joint2 is held at its state, and the key changes with it beyond the tolerance."""
    key = geometry_key(_goal(two_link_model, 0.3))
    assert tuple(key.planned) == ('joint1',) and key.held == {'joint2': 0.3}
    assert geometry_key(_goal(two_link_model, 0.3 + 0.1 * HELD_TOLERANCE)).key == key.key
    assert geometry_key(_goal(two_link_model, 0.3 + 10 * HELD_TOLERANCE)).key != key.key
    assert geometry_key(_goal(two_link_model, 0.3, version=2)).key != key.key
    every = geometry_key(_goal(two_link_model, 0.3, planned=()))
    assert tuple(every.planned) == ('joint1', 'joint2') and every.held == {}


@pytest.mark.slow  # three builds, two of them sampling the self-collision pairs
def test_cache_reuses_the_geometry_and_nearby_sampled_pairs(two_link_model):
    """Show the same key returns the same geometry; a jitter keeps the pairs; a move samples."""
    cache = GeometryCache()
    model, first, sampling = cache.get(_goal(two_link_model, 0.3))
    assert sampling is not None and sampling.held == {'joint2': 0.3}
    assert 'self-collision link pairs checked (0 disabled by the SRDF)' in sampling.message()
    assert model.held_positions == {'joint2': 0.3}
    assert not cache.needs_build(_goal(two_link_model, 0.3))
    assert cache.get(_goal(two_link_model, 0.3))[1] is first
    sampled = cache.sampled_pairs
    _, jittered, sampling = cache.get(_goal(two_link_model, 0.3 + 1e-5))
    assert jittered is not first and sampling is None and cache.sampled_pairs is sampled
    assert jittered.self_pairs == first.self_pairs
    _, moved, sampling = cache.get(_goal(two_link_model, 0.3 + 10 * PAIR_REUSE_TOLERANCE))
    assert sampling is not None and cache.sampled_pairs is not sampled


def test_unknown_srdf_links_are_reported_and_a_failed_key_is_remembered(two_link_model):
    """Show a build names SRDF links the robot lacks, and a failed key is not wanted again."""
    cache = GeometryCache()
    disabled = frozenset({('gripper', 'link1')})
    goal = _goal(two_link_model, 0.0, disabled=disabled)
    _, _, sampling = cache.get(goal)
    assert sampling.unknown_links == ['gripper'] and sampling.disabled == disabled
    other = _goal(two_link_model, 0.5)
    assert cache.needs_build(other)
    cache.failed(other)
    assert not cache.needs_build(other)
