# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Planning: the potential field, its descent, the escapes, and finishing a path.

``planner.Planner`` runs a plan; ``result`` holds what it returns. The field
(``control_points``, ``potentials``, ``field``) is descended (``descent``); stalls are escaped
(``escapes``); found paths are shortcut, verified (``motion_check``, ``advancement``) and
repaired (``finish``), then timed (``timing``).
"""
