# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""How fast joints can move link geometry, and distances remembered as bounds through it.

A link's points move at most |Δq| · lever along a straight joint motion; a distance
measured at q0 is then a bound of the same distance at q.
"""

import numpy as np

from ..model.robot_model import RobotModel


def link_levers(model: RobotModel, link_radii: np.ndarray) -> np.ndarray:
    """Return per planned joint and link (n, L) a bound of the link's distance to the axis.

    In metres, 0 when the joint does not move the link. Prismatic joints move every point by
    exactly the joint change: their lever is 1.
    """
    distance, moves = model.chain_offsets()
    levers = np.where(moves, distance + link_radii[None, :], 0.0)
    for k in range(model.dof):
        if model.is_prismatic(model.joint_names[k]):
            levers[k] = moves[k].astype(float)
    return levers


def pair_joints(model: RobotModel, levers_a: np.ndarray, levers_b: np.ndarray) -> np.ndarray:
    """Return (P, n): 1 for the joints that can change the distance of each element pair.

    A joint that moves both elements through one URDF joint carries them together; a mimic
    joint (several URDF joints) may not.
    """
    together = (levers_a.T > 0.0) & (levers_b.T > 0.0) & ~model.drives_several_joints()[None]
    return (((levers_a.T > 0.0) | (levers_b.T > 0.0)) & ~together).astype(float)


class DistanceMemo:
    """Distances measured at earlier configurations, as bounds of the same distances now.

    A distance d measured at q0 changes by at most Σ_k |q_k - q0_k| · rate_k along the
    straight motion from q0 to q, so d(q) ≥ d(q0) - |q - q0| · rate. A descent moves little
    per step: a pair measured beyond a query's cutoff stays beyond it for several steps.
    """

    def __init__(self, rates: np.ndarray):
        """Remember nothing yet; ``rates`` (M, n) bound each joint's closing speed [m/rad]."""
        self.rates = rates
        self.distance = np.full(len(rates), -np.inf)
        self.q = np.zeros(rates.shape)

    def beyond(self, q: np.ndarray, entries: np.ndarray, cutoff) -> np.ndarray:
        """Return a mask over ``entries``: True where the bound at ``q`` is ≥ ``cutoff``."""
        return self.bounds(np.asarray(q, float)[None], entries)[0] >= cutoff

    def bounds(self, configurations: np.ndarray, entries: np.ndarray) -> np.ndarray:
        """Return what the remembered ``entries`` (m,) bound at configurations (K, n): (K, m)."""
        travel = np.abs(configurations[:, None, :] - self.q[entries][None]) * \
            self.rates[entries][None]
        return self.distance[entries][None] - travel.sum(axis=2)

    def store(self, q: np.ndarray, entry: int, distance: float) -> None:
        """Remember ``distance`` of ``entry`` measured at ``q``."""
        self.distance[entry] = distance
        self.q[entry] = q
