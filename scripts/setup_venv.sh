#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
#
# Create <repo>/.venv with Python 3.12 and install requirements-test.txt into it.
# Idempotent: pip runs only when the requirements files changed since the last
# successful install (sha256 stamp). The package itself is NOT installed: tests and
# the demo import it from the source tree through PYTHONPATH.
set -euo pipefail

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${REPO_ROOT}/.venv"
STAMP="${VENV}/.requirements.sha256"

find_python312() {
    local candidate
    if candidate="$(command -v python3.12 2>/dev/null)" \
        && "${candidate}" -c 'import sys; assert sys.version_info[:2] == (3, 12)' \
            >/dev/null 2>&1; then
        echo "${candidate}"
        return 0
    fi
    for candidate in /root/.pyenv/versions/3.12*/bin/python; do
        if [ -x "${candidate}" ] \
            && "${candidate}" -c 'import sys; assert sys.version_info[:2] == (3, 12)' \
                >/dev/null 2>&1; then
            echo "${candidate}"
            return 0
        fi
    done
    return 1
}

if [ ! -x "${VENV}/bin/python" ]; then
    if ! PYTHON="$(find_python312)"; then
        echo "setup_venv.sh: no working Python 3.12 found (tried python3.12 on PATH and" \
            "/root/.pyenv/versions/3.12*/bin/python); install Python 3.12 first." >&2
        exit 1
    fi
    echo "setup_venv.sh: creating ${VENV} with ${PYTHON}" >&2
    "${PYTHON}" -m venv "${VENV}"
    rm -f "${STAMP}"
fi

WANT="$(cd "${REPO_ROOT}" && cat requirements.txt requirements-test.txt | sha256sum | cut -d' ' -f1)"
HAVE="$(cat "${STAMP}" 2>/dev/null || true)"
if [ "${WANT}" != "${HAVE}" ]; then
    echo "setup_venv.sh: installing requirements-test.txt into ${VENV}" >&2
    "${VENV}/bin/python" -m pip install --disable-pip-version-check -q \
        -r "${REPO_ROOT}/requirements-test.txt"
    echo "${WANT}" > "${STAMP}"
fi
