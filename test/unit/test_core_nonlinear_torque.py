"""n(q, q') (eq. 3) for the planar arm against Lagrange's equations derived in the test.

Coriolis/centrifugal torques from the Christoffel symbols of the closed-form
mass matrix, c_i = sum_jk 1/2 (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) q'_j q'_k,
with dH/dq by central differences of the closed form.  Gravity: the default
model has gravity along -z, normal to the plane of motion, so it contributes
nothing; with gravity in the plane (-y) it adds dU/dq from U = g sum_k m_k y_k.
"""

import numpy as np
import pytest

from ddarm_idic.core.dynamics import nonlinear_torque
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.terms import robot_terms
from core_cases import ARM, L, M, christoffel_coriolis_torque

G = 9.81
ARM_GRAVITY_IN_PLANE = load_arm_model(gravity=(0.0, -G, 0.0))


def gravity_torque(q):
    """dU/dq_i for U = G sum_k m_k y_k, y_k the height (along +y) of the centre of link k."""
    phi = np.cumsum(q)
    g = np.zeros(3)
    for k in range(3):
        for i in range(k + 1):
            # d y_k / d q_i = sum_{i <= j < k} l_j cos(phi_j) + c_k cos(phi_k)
            dy = sum(L[j] * np.cos(phi[j]) for j in range(i, k)) + 0.5 * L[k] * np.cos(phi[k])
            g[i] += G * M[k] * dy
    return g


RNG = np.random.default_rng(43)
STATES = [(RNG.uniform(-np.pi, np.pi, 3), RNG.normal(scale=2.0, size=3)) for _ in range(10)]


@pytest.mark.parametrize("q, dq", STATES)
def test_nonlinear_torque_equals_christoffel_coriolis_without_in_plane_gravity(q, dq):
    expected = christoffel_coriolis_torque(q, dq)
    scale = np.abs(expected).max()
    assert scale > 1e-2
    np.testing.assert_allclose(nonlinear_torque(ARM, q, dq), expected, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(robot_terms(ARM, q, dq).n, expected, rtol=0, atol=1e-7 * scale)
    # at rest nothing acts in the plane: gravity along -z does no work
    assert np.abs(nonlinear_torque(ARM, q, np.zeros(3))).max() < 1e-9


@pytest.mark.parametrize("q, dq", STATES)
def test_in_plane_gravity_adds_potential_gradient(q, dq):
    expected = christoffel_coriolis_torque(q, dq) + gravity_torque(q)
    np.testing.assert_allclose(
        nonlinear_torque(ARM_GRAVITY_IN_PLANE, q, dq), expected, rtol=0, atol=1e-7 * np.abs(expected).max()
    )
