# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of processes: stopping a node process with SIGINT, then kill."""

import signal
import subprocess
import sys

from workspace_pf_planner.processes import stop_process


def test_sigint_stops_a_process_that_handles_it():
    """Show a process that exits on Ctrl-C is stopped by SIGINT, not killed.

    The child installs Python's Ctrl-C handler and unblocks SIGINT itself, then says it runs:
    on fresh clones' CI runs a child spawned late in the suite left SIGINT unanswered (an
    ignored or blocked disposition inherited from the test process is the suspect), and a
    signal sent during the interpreter's start may come before any handler.
    """
    code = ('import signal, time; signal.signal(signal.SIGINT, signal.default_int_handler); '
            'signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT}); '
            'print("ready", flush=True); time.sleep(30)')
    process = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline().strip() == 'ready'
    stop_process(process, timeout=10.0)
    assert process.returncode not in (None, -signal.SIGKILL), _signal_state()
    process.stdout.close()


def _signal_state():
    """This process's blocked and ignored signal masks (/proc), for a failure's message."""
    with open('/proc/self/status') as status:
        return [line.strip() for line in status if line.startswith(('SigBlk', 'SigIgn'))]


def test_a_process_ignoring_sigint_is_killed_after_the_timeout():
    """Show a process that ignores SIGINT is killed once the timeout has passed."""
    code = ('import signal, sys, time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
            'print("ready", flush=True); time.sleep(30)')
    process = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline().strip() == 'ready'
    stop_process(process, timeout=0.5)
    assert process.returncode == -signal.SIGKILL
    process.stdout.close()


def test_an_exited_process_is_left_alone():
    """Show stopping a process that already ended does nothing."""
    process = subprocess.Popen([sys.executable, '-c', 'pass'])
    process.wait()
    stop_process(process)
    assert process.returncode == 0
