# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
"""Build the package with colcon into a temporary workspace and run the installed CLI."""

import json
import os
from pathlib import Path
import shlex
import subprocess
import sys

import pytest

# Over DDS or a colcon build: seconds per test.
pytestmark = [pytest.mark.e2e, pytest.mark.slow]
REPO_ROOT = Path(__file__).resolve().parent.parent
PACKAGE = 'workspace_pf_planner'
# The venv's bin directory; not resolved, so a venv's python symlink keeps its venv.
VENV_BIN = Path(sys.executable).parent
BUILD_TIMEOUT = 600  # [s]
RUN_TIMEOUT = 300  # [s]


def _clean_env():
    """Return an environment with the venv first on PATH and no source-tree PYTHONPATH."""
    env = dict(os.environ)
    env['PATH'] = str(VENV_BIN) + os.pathsep + env.get('PATH', '')
    # The installed package must be the one imported, not the source tree.
    env.pop('PYTHONPATH', None)
    env.pop('AMENT_PREFIX_PATH', None)
    env.pop('COLCON_PREFIX_PATH', None)
    return env


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build the repository once with colcon; return the temporary workspace directory."""
    colcon = VENV_BIN / 'colcon'
    if not colcon.exists():
        pytest.fail(f'colcon not found next to {sys.executable}: install requirements-test.txt')
    ws = tmp_path_factory.mktemp('colcon_ws')
    cmd = [
        str(colcon), '--log-base', str(ws / 'log'), 'build',
        '--base-paths', str(REPO_ROOT),
        '--build-base', str(ws / 'build'),
        '--install-base', str(ws / 'install'),
        '--event-handlers', 'console_direct+',
    ]
    proc = subprocess.run(
        cmd, cwd=ws, env=_clean_env(), capture_output=True, text=True,
        timeout=BUILD_TIMEOUT)
    assert proc.returncode == 0, \
        f'colcon build failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}'
    return ws


@pytest.mark.e2e
def test_executables_installed(workspace):
    """Show that colcon installs both console scripts where `ros2 run` looks for them."""
    lib = workspace / 'install' / PACKAGE / 'lib' / PACKAGE
    for name in ('workspace-pf-plan', 'planner_node'):
        exe = lib / name
        assert exe.is_file(), f'{exe} missing'
        assert os.access(exe, os.X_OK), f'{exe} not executable'


@pytest.mark.e2e
def test_share_files_installed(workspace):
    """Show that package.xml, the ament index marker and config/ are installed."""
    prefix = workspace / 'install' / PACKAGE
    share = prefix / 'share' / PACKAGE
    assert (share / 'package.xml').is_file()
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE).is_file()
    for name in sorted(p.name for p in (REPO_ROOT / 'config').iterdir() if p.is_file()):
        assert (share / 'config' / name).is_file(), f'config/{name} not installed'
    assert (share / 'config' / 'two_link.yaml').is_file()


@pytest.mark.e2e
def test_installed_cli_reaches_two_link_goal(workspace):
    """Show that the installed workspace-pf-plan solves the two-link scene (exit 0, reached)."""
    prefix = workspace / 'install' / PACKAGE
    exe = prefix / 'lib' / PACKAGE / 'workspace-pf-plan'
    config = prefix / 'share' / PACKAGE / 'config'
    result = workspace / 'r.json'
    command = ' '.join(shlex.quote(str(a)) for a in (
        exe, config / 'two_link_scene.yaml',
        '--params', config / 'two_link.yaml',
        '--output', result))
    setup = shlex.quote(str(workspace / 'install' / 'setup.bash'))
    proc = subprocess.run(
        ['bash', '-c', f'source {setup} && {command}'],
        cwd=workspace, env=_clean_env(), capture_output=True, text=True,
        timeout=RUN_TIMEOUT)
    assert proc.returncode == 0, \
        f'workspace-pf-plan exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}'
    plan = json.loads(result.read_text())
    assert plan['status'] == 'reached', plan.get('message')
