# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The rate-limited log: each cause once, then with a count; any severity in any order."""

import re
import time

from rclpy.logging import get_logger, LoggingSeverity

from workspace_pf_planner.supervisor.rate_limited_log import log_cause, RateLimitedLog


class Recorder:
    """A logger that records (severity, message)."""

    def __init__(self):
        """Start with no records."""
        self.records = []

    def error(self, message):
        """Record an error."""
        self.records.append(('error', message))

    def warning(self, message):
        """Record a warning."""
        self.records.append(('warning', message))

    def info(self, message):
        """Record an info line."""
        self.records.append(('info', message))


def test_rate_limited_log_takes_any_severity_in_any_order():
    """Show one rate-limited log reports a warning, an error, info and a warning again.

    rclpy refuses a call site whose severity changes (ValueError); a node that logged a
    refused joint state and then an unusable robot description used to die there. On the
    real rclpy logger each severity has its own call site; the recorder sees them in order.
    """
    logger = get_logger('rate_limited_log_test')
    levels = ('warning', 'error', 'info', 'warning')
    for k, level in enumerate(levels):
        RateLimitedLog(logger)(level, f'cause {k}', f'a {level} message')
    severities = sorted(int(c['severity']) for c in logger.contexts.values())
    assert severities == sorted(int(s) for s in (LoggingSeverity.WARN, LoggingSeverity.ERROR,
                                                 LoggingSeverity.INFO))
    records = Recorder()
    log = RateLimitedLog(records)
    for k, level in enumerate(levels):
        log(level, f'cause {k}', f'a {level} message')
    assert records.records == [(level, f'a {level} message') for level in levels]


def test_a_cause_is_logged_once_per_interval_then_with_the_count():
    """Show repeats of one cause are suppressed, then counted in its next report."""
    records = Recorder()
    log = RateLimitedLog(records, interval=0.2)
    for _ in range(5):
        log('warning', 'flood', 'bad joint state')
    log('warning', 'other', 'another cause')
    assert records.records == [('warning', 'bad joint state'), ('warning', 'another cause')]
    time.sleep(0.25)
    log('warning', 'flood', 'bad joint state')
    assert records.records[-1] == ('warning', 'bad joint state (4 more like this since the '
                                              'last report)')


def test_cause_blanks_numbers_and_quoted_names():
    """Show messages that differ only in numbers, quoted names or lists share one cause."""
    a = log_cause('joint_states', "joint 'a' has 3 names but 2 positions [1.0, 2.0]")
    b = log_cause('joint_states', "joint 'b' has 4 names but 1 positions [5]")
    assert a == b and a.startswith('joint_states:')
    assert log_cause('goal', 'no joint state') != log_cause('goal', 'no robot model')
    assert re.fullmatch(r'x:.{0,80}', log_cause('x', 'y' * 200))
