"""Pinocchio's H(q) for config/ddarm2.urdf equals the textbook closed form of a 3-link planar arm.

Derived here (coded in core_cases.closed_form_mass_matrix), independently of
the URDF parser: link i has length l_i, mass m_i at mid-link (c_i = l_i / 2)
and a slender-rod inertia I_i = m_i l_i^2 / 12 about its centre; absolute link
angles phi_k = q_1 + ... + q_k.  From the kinetic energy
T = 1/2 sum_k (m_k |p_k'|^2 + I_k phi_k'^2):

  H11 = I1 + I2 + I3 + m1 c1^2 + m2 (l1^2 + c2^2 + 2 l1 c2 cos q2)
        + m3 (l1^2 + l2^2 + c3^2 + 2 l1 l2 cos q2 + 2 l1 c3 cos(q2 + q3) + 2 l2 c3 cos q3)
  H12 = I2 + I3 + m2 (c2^2 + l1 c2 cos q2)
        + m3 (l2^2 + c3^2 + l1 l2 cos q2 + l1 c3 cos(q2 + q3) + 2 l2 c3 cos q3)
  H13 = I3 + m3 (c3^2 + l1 c3 cos(q2 + q3) + l2 c3 cos q3)
  H22 = I2 + I3 + m2 c2^2 + m3 (l2^2 + c3^2 + 2 l2 c3 cos q3)
  H23 = I3 + m3 (c3^2 + l2 c3 cos q3)
  H33 = I3 + m3 c3^2
"""

import numpy as np
import pytest

from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.terms import robot_terms
from core_cases import ARM, L, M, closed_form_mass_matrix

RNG = np.random.default_rng(41)
CONFIGS = [np.zeros(3), np.array([0.0, np.pi / 2, -np.pi / 2])] + [
    RNG.uniform(-np.pi, np.pi, 3) for _ in range(10)
]


@pytest.mark.parametrize("q", CONFIGS)
def test_pinocchio_mass_matrix_equals_closed_form(q):
    expected = closed_form_mass_matrix(q)
    np.testing.assert_allclose(mass_matrix(ARM, q), expected, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(robot_terms(ARM, q, np.zeros(3)).H, expected, rtol=1e-9, atol=1e-12)


def test_closed_form_spot_value_stretched_arm():
    """Sanity of the formula itself: stretched out, H11 is the inertia of three rods about the base."""
    # rods end to end about the base: sum_k (m_k l_k^2 / 12 + m_k d_k^2), d_k = distance of centre
    d = (0.20, 0.55, 0.80)
    expected = sum(m * lk**2 / 12 + m * dk**2 for m, lk, dk in zip(M, L, d))
    assert closed_form_mass_matrix(np.zeros(3))[0, 0] == pytest.approx(expected, rel=1e-12)
    assert mass_matrix(ARM, np.zeros(3))[0, 0] == pytest.approx(expected, rel=1e-9)
