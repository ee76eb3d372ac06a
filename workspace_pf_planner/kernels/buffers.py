# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Growing result buffers of the compiled kernels: found pairs are few, their bound is not.

A kernel that sized its results by the bound (elements x obstacles: hundreds of thousands
for a cloud's boxes) would allocate and fill more than it measures; it starts small and
doubles instead.
"""

import numba
import numpy as np


@numba.njit(cache=True)
def doubled(values):
    """Return ``values`` (1-D) copied into an array twice as long (the rest uninitialized)."""
    out = np.empty(2 * values.shape[0], dtype=values.dtype)
    out[:values.shape[0]] = values
    return out
