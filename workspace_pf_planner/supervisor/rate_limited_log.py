# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""A log that reports each cause once, then at most once per interval with a count.

A publisher that sends the same bad message at 100 Hz must not flood the log; what was
suppressed is counted in the next report of that cause.
"""

import math
import re
import threading
import time
from typing import Dict, Tuple

# A cause is logged once, then at most once per this interval with a count [s].
LOG_INTERVAL = 10.0


def log_cause(topic: str, message: str) -> str:
    """Return a rate-limiting key: the message with its numbers and quoted names blanked."""
    return topic + ':' + re.sub(r"'[^']*'|\[[^\]]*\]|[-+.\deE]+", '_', message)[:80]


class RateLimitedLog:
    """Log each cause once, then at most once per interval with the number suppressed.

    ``logger`` is anything with ``error``, ``warning`` and ``info`` methods (an rclpy logger).
    """

    def __init__(self, logger, interval: float = LOG_INTERVAL):
        """Log through ``logger``, each cause at most once per ``interval`` [s]."""
        self._logger = logger
        self._interval = interval
        self._seen: Dict[str, Tuple[float, int]] = {}
        self._lock = threading.Lock()

    def __call__(self, level: str, cause: str, message: str) -> None:
        """Log ``message`` at ``level`` ('error', 'warning', else info) unless ``cause`` is due."""
        now = time.monotonic()
        with self._lock:
            last, suppressed = self._seen.get(cause, (-math.inf, 0))
            if now - last < self._interval:
                self._seen[cause] = (last, suppressed + 1)
                return
            self._seen[cause] = (now, 0)
        if suppressed:
            message += f' ({suppressed} more like this since the last report)'
        # One call per severity: rclpy refuses a call site whose severity changes
        # ("Logger severity cannot be changed between calls"), and the callback dies.
        if level == 'error':
            self._logger.error(message)
        elif level == 'warning':
            self._logger.warning(message)
        else:
            self._logger.info(message)
