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

cd "${REPO_ROOT}"
exec "${REPO_ROOT}/.venv/bin/python" -m pytest -q test "$@"
