#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Run the test suite from the source tree: scripts/run_tests.sh [pytest args...]
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"${REPO_ROOT}/scripts/setup_venv.sh"
# shellcheck source=ros_env.sh
source "${REPO_ROOT}/scripts/ros_env.sh"
# The planner's numba kernels: compiled here once per checkout (~22 s), loaded afterwards
# (~1 s), so that no node's first plan waits for the compiler.
echo "${0##*/}: loading the planner's compiled kernels (the first run compiles them)" >&2
"${REPO_ROOT}/.venv/bin/python" -c \
    'from workspace_pf_planner.planning.warmup import load_compiled_kernels; load_compiled_kernels()'

cd "${REPO_ROOT}"
exec "${REPO_ROOT}/.venv/bin/python" -m pytest -q test "$@"
