# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of planning.warmup: loading every compiled kernel before the first plan."""

import json
import os
import subprocess
import sys

import pytest

from conftest import REPO_ROOT


@pytest.mark.slow
def test_kernel_loading_runs_every_kernel_when_it_must_compile(tmp_path):
    """Show load_compiled_kernels compiles every kernel even from an empty numba cache.

    The node and the scripts call it so that no plan compiles a kernel; compiling the field
    inside the descent's first evaluation outlasts a plan's time budget, and a descent that
    stopped there left the compiled loop uncompiled (a fresh clone's node then compiled it
    during its first goals). A process with its own empty cache directory compiles all.
    """
    script = (
        'import json, numba\n'
        'from workspace_pf_planner import kernels\n'
        'from workspace_pf_planner.planning.warmup import load_compiled_kernels\n'
        'load_compiled_kernels()\n'
        'print(json.dumps({name: len(f.signatures) for name, f in vars(kernels).items()\n'
        '                  if isinstance(f, numba.core.registry.CPUDispatcher)}))\n')
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    done = subprocess.run([sys.executable, '-c', script], env=env, capture_output=True,
                          text=True, timeout=600, cwd=REPO_ROOT)
    assert done.returncode == 0, done.stderr
    signatures = json.loads(done.stdout.strip().splitlines()[-1])
    assert {'descend', 'first_sphere_contact', 'sphere_descent_field', 'forward_kinematics',
            'point_jacobians'} <= set(signatures)
    assert all(count >= 1 for count in signatures.values()), signatures
