#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Run the demo from the source tree: scripts/run_demo.sh [demo args...]
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"${REPO_ROOT}/scripts/setup_venv.sh"
# shellcheck source=ros_env.sh
source "${REPO_ROOT}/scripts/ros_env.sh"

exec "${REPO_ROOT}/.venv/bin/python" -m workspace_pf_planner.demo "$@"
