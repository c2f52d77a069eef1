"""With W = H the general extended impedance law (eq. 23, M_Ed = Lambda_E) is IDIC (eqs. 28-29).

At random states, references and contact forces, ``extended_impedance_torque``
on the W = H decomposition gives the same tau, tau_P and tau_N as
``idic_torque``, and both satisfy the partition tau = tau_P + tau_N + n (eq. 24).
With W = I the general law gives a different torque, so the equality is not an
accident of the inputs.
"""

import numpy as np
import pytest

from ddarm_idic.core.control_law import (
    ImpedanceGains,
    extended_impedance_torque,
    idic_torque,
)
from ddarm_idic.core.decomposition import decompose
from ddarm_idic.core.terms import robot_terms
from core_cases import ARM, random_cases

GAINS = ImpedanceGains()


@pytest.mark.parametrize("q, dq, reference, dx_Nd, ddx_Nd, f", random_cases(10, seed=61))
def test_general_law_with_inertia_metric_is_idic(q, dq, reference, dx_Nd, ddx_Nd, f):
    terms = robot_terms(ARM, q, dq)
    ets = decompose(terms, terms.H, terms.dH)
    idic = idic_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS)
    general = extended_impedance_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS)
    scale = np.abs(idic.tau).max()
    for a, b in ((idic.tau, general.tau), (idic.tau_P, general.tau_P), (idic.tau_N, general.tau_N)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * scale)
    for torques in (idic, general):
        np.testing.assert_allclose(torques.tau, torques.tau_P + torques.tau_N + torques.n, rtol=1e-14, atol=1e-12)
        np.testing.assert_allclose(torques.n, terms.n, rtol=1e-14)

    ets_I = decompose(terms, np.eye(ARM.n), np.zeros((ARM.n, ARM.n)))
    other = extended_impedance_torque(ets_I, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS)
    assert np.abs(other.tau - idic.tau).max() > 1e-3 * scale
