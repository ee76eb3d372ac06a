# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of params: defaults, ranges, list shapes, YAML files, replace()."""

import pytest

from conftest import config_path
from workspace_pf_planner.exceptions import ParameterError
from workspace_pf_planner.params import PARAMETERS, PlannerParameters


def test_defaults_validate_and_match_specs():
    """Show the default parameter set validates and equals each spec's default."""
    params = PlannerParameters()
    assert set(params.to_dict()) == set(PARAMETERS)
    for name, spec in PARAMETERS.items():
        assert getattr(params, name) == spec.default, name
        if spec.minimum is not None and isinstance(spec.default, (int, float)):
            assert spec.minimum <= spec.default <= spec.maximum, name


@pytest.mark.parametrize('name, value', [
    ('influence_distance', -0.1),
    ('influence_distance', 0.0),
    ('step_size', 0.0),
    ('step_size', float('nan')),
    ('goal_tolerance', float('inf')),
    ('repulsive_gain', -1.0),
    ('velocity_scaling', 1.5),
    ('max_iterations', 0),
    ('max_iterations', 2.5),
    ('time_limit', 'fast'),
    ('floating_repulsive', 1),
    ('step_size', True),
])
def test_out_of_range_values_name_the_parameter(name, value):
    """Show bad values raise ParameterError whose message names the parameter."""
    with pytest.raises(ParameterError, match=name):
        PlannerParameters(**{name: value})


def test_coercion_of_whole_numbers():
    """Show ints are accepted for floats and whole floats for ints."""
    params = PlannerParameters(step_size=1, max_iterations=100.0)
    assert isinstance(params.step_size, float) and params.step_size == 1.0
    assert isinstance(params.max_iterations, int) and params.max_iterations == 100


def test_list_shapes_checked():
    """Show offsets need 3 numbers per link and gains one per link."""
    with pytest.raises(ParameterError, match='attractive_offsets'):
        PlannerParameters(attractive_links=('a', 'b'), attractive_offsets=(0.0,) * 5)
    with pytest.raises(ParameterError, match='repulsive_offsets'):
        PlannerParameters(repulsive_links=('a',), repulsive_offsets=(0.0, 0.0))
    with pytest.raises(ParameterError, match='attractive_gains'):
        PlannerParameters(attractive_links=('a', 'b'), attractive_gains=(1.0,))
    with pytest.raises(ParameterError, match='attractive_gains'):
        PlannerParameters(attractive_links=('a',), attractive_gains=(-1.0,))
    with pytest.raises(ParameterError, match='influence_override'):
        PlannerParameters(influence_override_names=('table',))
    with pytest.raises(ParameterError, match='attractive_offsets'):
        PlannerParameters(attractive_links=('a',), attractive_offsets=(0.0, float('nan'), 0.0))
    with pytest.raises(ParameterError, match='attractive_links'):
        PlannerParameters(attractive_links='link2')
    ok = PlannerParameters(attractive_links=['a'], attractive_offsets=[1, 2, 3])
    assert ok.attractive_links == ('a',) and ok.attractive_offsets == (1.0, 2.0, 3.0)


@pytest.mark.parametrize('name', ['two_link.yaml', 'planar_polygon.yaml', 'panda.yaml'])
def test_from_yaml_reads_config_files(name):
    """Show every parameter file in config/ loads and validates."""
    params = PlannerParameters.from_yaml(config_path(name))
    assert params.attractive_links
    assert len(params.attractive_offsets) == 3 * len(params.attractive_links)


def test_from_yaml_values():
    """Show the values of config/two_link.yaml arrive as written."""
    params = PlannerParameters.from_yaml(config_path('two_link.yaml'))
    assert params.attractive_links == ('link2', 'tool_link')
    assert params.repulsive_links == ('link1', 'link2', 'link2', 'tool_link')
    assert params.influence_distance == pytest.approx(0.3)
    assert params.step_size == pytest.approx(0.01)
    assert params.max_iterations == 5000
    panda = PlannerParameters.from_yaml(config_path('panda.yaml'))
    assert panda.planned_joints == tuple(f'panda_joint{i}' for i in range(1, 8))
    assert panda.velocity_scaling == pytest.approx(0.5)


def test_from_yaml_errors(tmp_path):
    """Show unreadable, invalid and out-of-range files raise ParameterError."""
    with pytest.raises(ParameterError, match='cannot read'):
        PlannerParameters.from_yaml(str(tmp_path / 'missing.yaml'))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters: [unclosed\n')
    with pytest.raises(ParameterError, match='YAML'):
        PlannerParameters.from_yaml(str(bad))
    unknown = tmp_path / 'unknown.yaml'
    unknown.write_text('/**:\n  ros__parameters:\n    step_sise: 0.1\n')
    with pytest.raises(ParameterError, match='step_sise'):
        PlannerParameters.from_yaml(str(unknown))
    negative = tmp_path / 'negative.yaml'
    negative.write_text('/**:\n  ros__parameters:\n    influence_distance: -0.2\n')
    with pytest.raises(ParameterError, match='influence_distance'):
        PlannerParameters.from_yaml(str(negative))
    plain = tmp_path / 'plain.yaml'
    plain.write_text('step_size: 0.05\n')
    assert PlannerParameters.from_yaml(str(plain)).step_size == pytest.approx(0.05)
    named = tmp_path / 'named.yaml'
    named.write_text('planner:\n  ros__parameters:\n    step_size: 0.03\n'
                     'other:\n  ros__parameters:\n    step_size: 0.5\n')
    assert PlannerParameters.from_yaml(str(named), 'planner').step_size == pytest.approx(0.03)


def test_replace_validates():
    """Show replace() copies with changes, validates them and rejects unknown names."""
    params = PlannerParameters()
    changed = params.replace(step_size=0.05)
    assert changed.step_size == 0.05 and params.step_size == PARAMETERS['step_size'].default
    with pytest.raises(ParameterError, match='step_size'):
        params.replace(step_size=0.0)
    with pytest.raises(ParameterError, match='stepsize'):
        params.replace(stepsize=0.1)
    with pytest.raises(ParameterError, match='unknown'):
        PlannerParameters.from_mapping({'nope': 1})
    assert PlannerParameters.from_mapping({'nope': 1}, ignore_unknown=True) == params
