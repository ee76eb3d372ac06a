# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Temporary re-export of ``workspace_pf_planner.ros.node`` and the node's decisions."""

from .ros.node import main, NODE_NAME, PlannerNode  # noqa: F401
from .ros.parameters import NODE_PARAMETERS, parameter_descriptor, parameter_value  # noqa: F401
from .supervisor.geometry_cache import HELD_TOLERANCE, PAIR_REUSE_TOLERANCE  # noqa: F401
from .supervisor.rate_limited_log import LOG_INTERVAL  # noqa: F401
from .supervisor.rate_limited_log import log_cause as _cause  # noqa: F401
from .supervisor.rate_limited_log import RateLimitedLog as _RateLimitedLog  # noqa: F401
from .supervisor.recheck import obstacles_fingerprint  # noqa: F401

if __name__ == '__main__':
    main()
