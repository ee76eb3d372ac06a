# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-exports of ``planning.potentials``."""

from .planning.potentials import (  # noqa: F401
    attractive, attractive_terms, repulsive, repulsive_terms)
