# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Robot descriptions into the node's model, and SRDFs into the pairs never checked."""

from typing import FrozenSet, NamedTuple, Optional, Sequence, Tuple

from ..exceptions import InputError, PlannerError
from ..model.srdf import parse_srdf_disabled_pairs
from ..model.robot_model import RobotModel


class Description(NamedTuple):
    """A robot description to parse, with where it came from."""

    source: str  # 'topic' | 'parameter' | 'urdf_path'
    text: str  # URDF XML, or the file path for urdf_path
    package_paths: Tuple[str, ...]


def initial_description(text: str, urdf_path: str, package_paths: Sequence[str]
                        ) -> Optional[Description]:
    """Return the start-up description: the robot_description parameter, else urdf_path."""
    if text:
        return Description('parameter', text, tuple(package_paths))
    if urdf_path:
        return Description('urdf_path', urdf_path, tuple(package_paths))
    return None


class Parsed(NamedTuple):
    """A parsed description: the model, or None with the error and the words to report."""

    model: Optional[RobotModel]
    error: str = ''  # the parser's words
    message: str = ''  # the words a goal is refused with


def parse_description(description: Description) -> Parsed:
    """Return the model of a description, or why it cannot be used."""
    try:
        if description.source == 'urdf_path':
            return Parsed(RobotModel.from_urdf_file(description.text,
                                                    description.package_paths))
        return Parsed(RobotModel.from_urdf_string(description.text, description.package_paths))
    except Exception as error:  # yourdfpy and trimesh raise more than PlannerError.
        words = str(error) if isinstance(error, PlannerError) \
            else f'{type(error).__name__}: {error}'
        return Parsed(None, words,
                      f'the robot description from {description.source} cannot be used: '
                      f'{words}')


def model_summary(model: RobotModel, source: str) -> str:
    """Return the log line of a parsed robot."""
    return (f'robot {model.name!r} from {source}: movable joints '
            f'{list(model.variable_names)}, planning frame {model.root_link!r}')


def parse_semantic(text: str) -> Tuple[FrozenSet[Tuple[str, str]], Optional[InputError]]:
    """Return an SRDF's disabled link pairs, and the error that made them empty, if any.

    A malformed SRDF leaves every pair to the sampling (safe: more pairs are checked).
    """
    try:
        return parse_srdf_disabled_pairs(text), None
    except InputError as error:
        return frozenset(), error


def read_srdf_file(path: str) -> Tuple[Optional[str], Optional[OSError]]:
    """Return the text of an SRDF file, or None and why it cannot be read."""
    try:
        with open(path, 'r', encoding='utf-8') as stream:
            return stream.read(), None
    except OSError as error:
        return None, error
