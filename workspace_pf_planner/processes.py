# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Stopping a node process the way ``ros2 run`` users do: Ctrl-C first, then kill."""

import signal
import subprocess


def stop_process(process: subprocess.Popen, timeout: float = 10.0) -> None:
    """Send SIGINT (the node shuts down cleanly on it); kill after ``timeout`` seconds [s]."""
    if process.poll() is not None:
        return
    process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
