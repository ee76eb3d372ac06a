# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
"""Run ament_flake8 over the whole repository."""

from pathlib import Path

from ament_flake8.main import main_with_errors
import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
# Build and install trees and the venv are not ours to lint (dot-directories are skipped by
# ament_flake8 itself; .venv is listed anyway for clarity).
EXCLUDES = ['.venv', 'build', 'install', 'log']


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8(monkeypatch):
    """Show that the sources pass ament_flake8 (its config: max line 99)."""
    # ament_flake8 walks the current directory for AMENT_IGNORE markers.
    monkeypatch.chdir(REPO_ROOT)
    rc, errors = main_with_errors(argv=[str(REPO_ROOT), '--exclude', *EXCLUDES])
    assert rc == 0, \
        'Found %d code style errors / warnings:\n' % len(errors) + \
        '\n'.join(errors)
