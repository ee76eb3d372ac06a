# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
"""Run ament_flake8 over the whole repository."""

from pathlib import Path

import ament_flake8
from ament_flake8.main import main_with_errors
import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
# Build and install trees and the venv are not ours to lint (dot-directories are skipped by
# ament_flake8 itself; .venv is listed anyway for clarity).
EXCLUDES = ['.venv', 'build', 'install', 'log']
AMENT_CONFIG = Path(ament_flake8.__file__).parent / 'configuration' / 'ament_flake8.ini'


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8(monkeypatch, tmp_path):
    """Show that the sources pass ament_flake8 (its config: max line 99)."""
    # ament_flake8 walks the current directory for AMENT_IGNORE markers.
    monkeypatch.chdir(REPO_ROOT)
    # Its config, in one process: flake8's worker processes are forked, and a fork of this
    # process (DDS and executor threads left by earlier tests) can deadlock the child.
    config = tmp_path / 'ament_flake8.ini'
    config.write_text(AMENT_CONFIG.read_text() + 'jobs = 1\n')
    rc, errors = main_with_errors(argv=[str(REPO_ROOT), '--config', str(config),
                                        '--exclude', *EXCLUDES])
    assert rc == 0, \
        'Found %d code style errors / warnings:\n' % len(errors) + \
        '\n'.join(errors)
