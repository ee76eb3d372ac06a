# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The parts of an SRDF the planner reads: the link pairs never checked for collision."""

from typing import FrozenSet, Tuple
from xml.etree import ElementTree

from ..exceptions import InputError


def parse_srdf_disabled_pairs(text: str) -> FrozenSet[Tuple[str, str]]:
    """Return the link pairs of an SRDF's ``<disable_collisions link1= link2=>`` elements."""
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise InputError(f'cannot parse the SRDF: {error}') from error
    return frozenset((e.get('link1'), e.get('link2')) for e in root.iter('disable_collisions')
                     if e.get('link1') and e.get('link2'))
