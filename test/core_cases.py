"""Shared setup of the core unit tests (imported by test_core_*.py).

The paper's arm, random non-singular configurations and states, random SPD
metrics, and the textbook closed-form mass matrix of the 3-link planar arm.
Every generator takes its own seed, so each test module draws exactly the
configurations it drew when it carried its own copy of these helpers.
"""

from __future__ import annotations

import numpy as np

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.terms import robot_terms

ARM = load_arm_model()

# link lengths (m) and masses (kg) of config/ddarm2.urdf, for the closed forms
L = (0.40, 0.30, 0.20)
M = (12.0, 7.5, 3.0)


def non_singular(q, min_sigma=0.05):
    """True when the smallest singular value of J(q) exceeds ``min_sigma`` (m)."""
    return np.linalg.svd(jacobian(ARM, q), compute_uv=False)[-1] > min_sigma


def _draw_non_singular(count, seed, complete, min_sigma):
    """``count`` items ``complete(rng, q)`` for uniform q in [-pi, pi)^n with J(q) non-singular.

    One generator seeded by ``seed`` draws q and then whatever ``complete``
    draws from it, in that order, so the sequence is fixed by the seed.
    """
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = rng.uniform(-np.pi, np.pi, ARM.n)
        if non_singular(q, min_sigma):
            out.append(complete(rng, q))
    return out


def random_configurations(count, seed, min_sigma=0.05):
    """Joint vectors whose Jacobian has smallest singular value > ``min_sigma`` (m)."""
    return _draw_non_singular(count, seed, lambda rng, q: q, min_sigma)


def random_states(count, seed, min_sigma=0.05):
    """(q, q', q'') at non-singular q, q' ~ N(0, 2^2), q'' ~ N(0, 5^2)."""

    def complete(rng, q):
        return q, rng.normal(scale=2.0, size=ARM.n), rng.normal(scale=5.0, size=ARM.n)

    return _draw_non_singular(count, seed, complete, min_sigma)


def random_cases(count, seed, min_sigma=0.05):
    """(q, q', task reference, x_Nd', x_Nd'', f) at non-singular q, for the control-law tests."""

    def complete(rng, q):
        dq = rng.normal(scale=1.5, size=ARM.n)
        x = robot_terms(ARM, q, dq).x
        reference = TaskReference(
            x + rng.normal(scale=0.01, size=2), rng.normal(scale=0.3, size=2), rng.normal(scale=2.0, size=2)
        )
        return q, dq, reference, rng.normal(size=ARM.r), rng.normal(size=ARM.r), rng.normal(scale=40, size=2)

    return _draw_non_singular(count, seed, complete, min_sigma)


def metric_cases(count, seed):
    """(q, kind) for ``count`` non-singular q, each with kind "random" (SPD W) and "inertia" (W = H)."""
    return [(q, kind) for q in random_configurations(count, seed=seed) for kind in ("random", "inertia")]


def metric(kind, q, rng):
    """The metric W of a ``metric_cases`` case: a random SPD matrix drawn from ``rng``, or H(q)."""
    return random_spd(ARM.n, rng) if kind == "random" else mass_matrix(ARM, q)


def random_spd(n, rng):
    """A random symmetric positive definite n x n matrix (eigenvalues >= 0.1)."""
    A = rng.normal(size=(n, n))
    return A @ A.T + 0.1 * np.eye(n)


def closed_form_mass_matrix(q):
    """H(q) of the 3-link planar arm from its kinetic energy (see test_core_mass_matrix_closed_form.py)."""
    l1, l2, _ = L
    m1, m2, m3 = M
    c1, c2, c3 = (length / 2 for length in L)
    I1, I2, I3 = (mass * length**2 / 12 for mass, length in zip(M, L))
    cos2, cos3, cos23 = np.cos(q[1]), np.cos(q[2]), np.cos(q[1] + q[2])
    H11 = (I1 + I2 + I3 + m1 * c1**2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * cos2)
           + m3 * (l1**2 + l2**2 + c3**2 + 2 * l1 * l2 * cos2 + 2 * l1 * c3 * cos23 + 2 * l2 * c3 * cos3))
    H12 = (I2 + I3 + m2 * (c2**2 + l1 * c2 * cos2)
           + m3 * (l2**2 + c3**2 + l1 * l2 * cos2 + l1 * c3 * cos23 + 2 * l2 * c3 * cos3))
    H13 = I3 + m3 * (c3**2 + l1 * c3 * cos23 + l2 * c3 * cos3)
    H22 = I2 + I3 + m2 * c2**2 + m3 * (l2**2 + c3**2 + 2 * l2 * c3 * cos3)
    H23 = I3 + m3 * (c3**2 + l2 * c3 * cos3)
    H33 = I3 + m3 * c3**2
    return np.array([[H11, H12, H13], [H12, H22, H23], [H13, H23, H33]])


def closed_form_tip_jacobian(q):
    """J(q) (2 x 3) of the planar arm's tip, differentiating its closed-form position."""
    angles = np.cumsum(q)
    J = np.zeros((2, 3))
    for i in range(3):
        J[0, i] = -sum(L[k] * np.sin(angles[k]) for k in range(i, 3))
        J[1, i] = sum(L[k] * np.cos(angles[k]) for k in range(i, 3))
    return J


def christoffel_coriolis_torque(q, dq, eps=1e-6):
    """C(q, q') q' from the Christoffel symbols of the closed-form H (central differences)."""
    dH = np.empty((3, 3, 3))  # dH[k] = dH/dq_k
    for k in range(3):
        step = np.zeros(3)
        step[k] = eps
        dH[k] = (closed_form_mass_matrix(q + step) - closed_form_mass_matrix(q - step)) / (2 * eps)
    c = np.zeros(3)
    for i in range(3):
        for j in range(3):
            for k in range(3):
                c[i] += 0.5 * (dH[k][i, j] + dH[j][i, k] - dH[i][j, k]) * dq[j] * dq[k]
    return c
