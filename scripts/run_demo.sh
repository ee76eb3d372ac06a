#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Run the demo from the source tree: scripts/run_demo.sh [demo args...]
# e.g. --robot panda (the joint goal), --robot panda --pose (a pose goal of the tool).
# It writes demo_<robot>.png (the motion) and demo_<robot>_joints.png (the joint states the
# emulated joint_trajectory_controller executed) into the current directory.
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

exec "${REPO_ROOT}/.venv/bin/python" -m workspace_pf_planner.demo "$@"
