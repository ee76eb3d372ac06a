# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
"""Run ament_pep257 over the whole repository."""

from pathlib import Path

from ament_pep257.main import main
import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
# Relative to REPO_ROOT; ament_pep257 skips dot-directories such as .venv itself.
EXCLUDES = ['.venv', 'build', 'install', 'log']
# The project writes Google-style docstrings (Args:, Returns:, Raises:). ament_pep257's
# default 'ament' convention enables the numpy section checks (D406, D407) and D213, which
# reject that style, so check the 'google' convention instead, keeping ament's leniency about
# missing docstrings (D100-D107).
ARGS = ['--convention', 'google',
        '--add-ignore', 'D100', 'D101', 'D102', 'D103', 'D104', 'D105', 'D106', 'D107']


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257(monkeypatch):
    """Show that the docstrings pass ament_pep257 (Google convention)."""
    monkeypatch.chdir(REPO_ROOT)
    rc = main(argv=['.', 'test', '--exclude', *EXCLUDES, *ARGS])
    assert rc == 0, 'Found code style errors / warnings'
