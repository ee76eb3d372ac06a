# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Collision geometry with python-fcl: shapes, sphere sets, distances, broad phase, checks.

Three versions of every link shape are kept: its convex hull (``fcl.Convex``), on which the
search checks contact; the exact triangle mesh (``fcl.BVHModel``), against which every
published path is validated; and a few dozen spheres fitted inside the hull
(``sphere_sets.fitted_spheres``), on which the descent measures its repulsion and the
collision checks screen their pairs with compiled loops, asking FCL only where the spheres
come within their deviation of contact. Obstacles are always exact. See docs/METHOD.md.
"""
