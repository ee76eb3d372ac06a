# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-exports of ``planning.timing`` and ``planning.finish.shortcut_path``."""

from .planning.finish import shortcut_path  # noqa: F401
from .planning.timing import segment_duration, time_parameterize, Trajectory  # noqa: F401
