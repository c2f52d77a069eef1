"""The tuned per-tick IDIC path equals the reference decomposition, step by step along a motion.

The reference (robot_terms + decompose + manipulability functions) is what the
identity tests check; this test pins the fast path used by the controller to it.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains, TaskReference, idic_torque
from ddarm_idic.core.decomposition import decompose
from ddarm_idic.core.idic_terms import IdicTerms
from ddarm_idic.core.objectives.manipulability import manipulability, manipulability_gradient
from ddarm_idic.core.null_reference import (
    null_acceleration_reference,
    null_velocity_reference_from,
)
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.terms import robot_terms


@pytest.fixture(scope="module")
def arm():
    return load_arm_model()


def test_fast_terms_equal_reference_along_a_motion(arm):
    rng = np.random.default_rng(7)
    fast = IdicTerms(arm)
    gains = ImpedanceGains()
    q = np.array([1.2, -1.9, -1.1])
    dq = rng.normal(size=3)
    V_fast = V_ref = None
    for _ in range(40):
        ets, x, m_value, dx_Nd, ddx_Nd = fast.compute(q, dq, V_fast, gains.kappa)
        terms = robot_terms(arm, q, dq)
        ref = decompose(terms, terms.H, terms.dH, V_ref)
        ref_dx_Nd = null_velocity_reference_from(
            ref.Lambda_N, ref.V, manipulability_gradient(arm, q), gains.kappa
        )
        ref_ddx_Nd = null_acceleration_reference(arm, q, dq, ref.V, gains.kappa)
        for name in ("V", "dV", "dx_N", "h_N", "Lambda", "Lambda_N", "H", "n", "h", "dx"):
            np.testing.assert_allclose(getattr(ets, name), getattr(ref, name), rtol=1e-9, atol=1e-10)
        np.testing.assert_allclose(x, terms.x, atol=1e-14)
        assert m_value == pytest.approx(manipulability(terms.J), rel=1e-12)
        np.testing.assert_allclose(dx_Nd, ref_dx_Nd, rtol=1e-9)
        # both are finite differences of the same derivative: the fast path's forward
        # difference of grad m has an O(s) truncation error (measured up to 2e-4 relative)
        np.testing.assert_allclose(ddx_Nd, ref_ddx_Nd, rtol=1e-3, atol=1e-6)
        reference = TaskReference(x + 0.01, rng.normal(size=2), rng.normal(size=2))
        f = np.array([rng.uniform(0, 50), 0.0])
        tau_fast = idic_torque(ets, x, reference, dx_Nd, ddx_Nd, f, gains).tau
        tau_ref = idic_torque(ref, terms.x, reference, dx_Nd, ddx_Nd, f, gains).tau
        np.testing.assert_allclose(tau_fast, tau_ref, rtol=1e-9, atol=1e-9)
        V_fast, V_ref = ets.V, ref.V
        q = q + 0.01 * dq
        dq = dq + 0.05 * rng.normal(size=3)
