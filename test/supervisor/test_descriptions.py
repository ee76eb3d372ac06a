# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Robot descriptions and SRDFs into the node's model and disabled pairs."""

from pathlib import Path

from workspace_pf_planner.supervisor import descriptions
from workspace_pf_planner.supervisor.descriptions import Description

TWO_LINK = Path(__file__).resolve().parents[2] / 'config' / 'two_link.urdf'


def test_start_up_description_prefers_the_parameter_to_the_file():
    """Show robot_description wins over urdf_path, and neither gives none."""
    assert descriptions.initial_description('<robot/>', 'a.urdf', ['p']) == \
        Description('parameter', '<robot/>', ('p',))
    assert descriptions.initial_description('', 'a.urdf', []).source == 'urdf_path'
    assert descriptions.initial_description('', '', []) is None


def test_descriptions_parse_or_say_why_not():
    """Show a URDF file and text parse; broken XML is refused with its source named."""
    by_path = descriptions.parse_description(Description('urdf_path', str(TWO_LINK), ()))
    assert by_path.model.name == 'two_link' and by_path.message == ''
    by_text = descriptions.parse_description(Description('topic', TWO_LINK.read_text(), ()))
    assert list(by_text.model.variable_names) == ['joint1', 'joint2']
    assert "'two_link' from topic" in descriptions.model_summary(by_text.model, 'topic')
    broken = descriptions.parse_description(Description('topic', '<robot name="x"', ()))
    assert broken.model is None and broken.error
    assert broken.message.startswith('the robot description from topic cannot be used: ')


def test_srdf_pairs_and_unreadable_files(tmp_path):
    """Show an SRDF's disabled pairs, a malformed one's error, and an unreadable file's."""
    pairs, error = descriptions.parse_semantic(
        '<robot name="r"><disable_collisions link1="a" link2="b" reason="Never"/></robot>')
    assert error is None and len(pairs) == 1
    pairs, error = descriptions.parse_semantic('<robot name="r"')
    assert pairs == frozenset() and error is not None
    srdf = tmp_path / 'r.srdf'
    srdf.write_text('<robot name="r"/>')
    assert descriptions.read_srdf_file(str(srdf)) == ('<robot name="r"/>', None)
    text, error = descriptions.read_srdf_file(str(tmp_path / 'missing.srdf'))
    assert text is None and isinstance(error, OSError)
