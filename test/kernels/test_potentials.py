# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""Tests of kernels.potentials: F = -∇U, continuous at d, zero beyond ρ0, finite at contact."""

import numpy as np
import pytest

from workspace_pf_planner.kernels.potentials import attractive, repulsive


def _fd_gradient(f, x, h=1e-7):
    """Central differences of a scalar function of a vector."""
    grad = np.zeros_like(x)
    for k in range(x.size):
        dx = np.zeros_like(x)
        dx[k] = h
        grad[k] = (f(x + dx) - f(x - dx)) / (2 * h)
    return grad


def test_attractive_force_is_minus_gradient():
    """Show F_att = -∇U_att on both branches (near and far from the goal)."""
    rng = np.random.default_rng(0)
    d = 0.3
    for scale in (0.05, 0.2, 1.0, 3.0):
        error = rng.normal(size=(4, 3)) * scale
        gain = rng.uniform(0.5, 2.0, size=4)
        _, F = attractive(error, gain, d)
        for i in range(4):
            def U(e, i=i):
                return attractive(e[None], gain[i:i + 1], d)[0][0]
            np.testing.assert_allclose(F[i], -_fd_gradient(U, error[i]), atol=1e-6)


def test_attractive_closed_forms():
    """Show U_att and F_att equal MATH.md's quadratic and conic expressions."""
    d, zeta = 0.5, 2.0
    near = np.array([[0.1, 0.2, -0.2]])
    far = np.array([[3.0, 0.0, 4.0]])
    U, F = attractive(near, zeta, d)
    assert U[0] == pytest.approx(0.5 * zeta * 0.09)
    np.testing.assert_allclose(F[0], -zeta * near[0])
    U, F = attractive(far, zeta, d)
    assert U[0] == pytest.approx(d * zeta * 5.0 - 0.5 * zeta * d ** 2)
    np.testing.assert_allclose(F[0], -d * zeta * far[0] / 5.0)
    assert np.linalg.norm(F[0]) == pytest.approx(d * zeta)
    U, F = attractive(np.zeros((1, 3)), zeta, d)
    assert U[0] == 0.0 and np.all(F == 0.0)


def test_attractive_continuous_at_switch_distance():
    """Show the attractive value and force are continuous across ‖e‖ = d."""
    d, zeta = 0.25, 1.5
    direction = np.array([0.6, 0.0, 0.8])
    inside = attractive((d - 1e-9) * direction[None], zeta, d)
    outside = attractive((d + 1e-9) * direction[None], zeta, d)
    assert inside[0][0] == pytest.approx(outside[0][0], abs=1e-8)
    np.testing.assert_allclose(inside[1], outside[1], atol=1e-8)
    assert inside[0][0] == pytest.approx(0.5 * zeta * d ** 2, abs=1e-8)


def test_repulsive_force_is_minus_gradient_along_distance():
    """Show F_rep = -dU_rep/dρ ∇ρ for ρ inside the influence distance."""
    rng = np.random.default_rng(0)
    rho0 = 0.3
    direction = rng.normal(size=(5, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    rho = rng.uniform(0.01, 0.29, size=5)
    gain = rng.uniform(0.1, 1.0, size=5)
    U, F = repulsive(rho, direction, gain, np.full(5, rho0))
    h = 1e-8
    U_plus, _ = repulsive(rho + h, direction, gain, np.full(5, rho0))
    U_minus, _ = repulsive(rho - h, direction, gain, np.full(5, rho0))
    dU = (U_plus - U_minus) / (2 * h)
    np.testing.assert_allclose(F, -dU[:, None] * direction, rtol=1e-5)
    np.testing.assert_allclose(U, 0.5 * gain * (1 / rho - 1 / rho0) ** 2)


def test_repulsive_force_is_minus_gradient_in_space():
    """Show F_rep = -∇_a U_rep for a point a near a plane obstacle (ρ = a_z, ∇ρ = e_z)."""
    gain, rho0 = 0.2, 0.5
    normal = np.array([0.0, 0.0, 1.0])

    def U(a):
        return repulsive(np.array([a[2]]), normal[None], np.array([gain]),
                         np.array([rho0]))[0][0]

    a = np.array([0.3, -0.1, 0.2])
    _, F = repulsive(np.array([a[2]]), normal[None], np.array([gain]), np.array([rho0]))
    np.testing.assert_allclose(F[0], -_fd_gradient(U, a), rtol=1e-5, atol=1e-9)
    assert F[0][2] > 0.0  # pushes away from the obstacle


def test_repulsion_zero_beyond_influence():
    """Show U_rep and F_rep vanish at and beyond ρ0, and are continuous there."""
    direction = np.array([[1.0, 0.0, 0.0]] * 3)
    U, F = repulsive(np.array([0.3, 0.31, 5.0]), direction, np.ones(3), np.full(3, 0.3))
    np.testing.assert_allclose(U, 0.0, atol=1e-15)
    np.testing.assert_allclose(F, 0.0, atol=1e-12)
    U, F = repulsive(np.array([0.3 - 1e-9]), direction[:1], np.ones(1), np.full(1, 0.3))
    assert U[0] < 1e-15 and np.linalg.norm(F) < 1e-6


@pytest.mark.parametrize('rho', [0.0, -0.05, 1e-12])
def test_repulsion_finite_at_contact_and_penetration(rho):
    """Show ρ <= 0 (contact, penetration) gives a finite, outward force, the floor's value."""
    direction = np.array([[0.0, 1.0, 0.0]])
    U, F = repulsive(np.array([rho]), direction, np.ones(1), np.full(1, 0.3),
                     min_distance=1e-3)
    U_floor, F_floor = repulsive(np.array([1e-3]), direction, np.ones(1), np.full(1, 0.3),
                                 min_distance=1e-3)
    assert np.all(np.isfinite(U)) and np.all(np.isfinite(F))
    assert F[0][1] > 0.0
    np.testing.assert_allclose(F, F_floor)
    np.testing.assert_allclose(U, U_floor)


def test_repulsion_grows_toward_the_obstacle():
    """Show the repulsive magnitude increases monotonically as ρ decreases."""
    rho = np.linspace(0.29, 0.001, 50)
    _, F = repulsive(rho, np.tile([1.0, 0.0, 0.0], (50, 1)), np.ones(50), np.full(50, 0.3))
    assert np.all(np.diff(F[:, 0]) > 0.0)
