"""IdicTerms equals the reference decomposition on arms of other sizes (r = 1 to 4).

Like test_idic_terms_match_reference (same bounds), along a motion with the basis
transported tick to tick, on: the paper's arm with the task axes swapped, a 4-joint
planar arm (r = 2), a 6-joint spatial arm with a prismatic joint and task (x, y, z)
(r = 3) and the same arm with task (z, x) (r = 4).  The reference is
robot_terms + decompose + the manipulability functions; x_Nd'' compares a forward
with a central difference, hence its looser bound.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.core.decomposition import decompose
from ddarm_idic.core.idic_terms import IdicTerms
from ddarm_idic.core.objectives.manipulability import manipulability, manipulability_gradient
from ddarm_idic.core.null_reference import (
    null_acceleration_reference,
    null_velocity_reference_from,
)
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.terms import robot_terms
from fast_arms import PLANAR4, SPATIAL6, load_chain, well_conditioned_states


@pytest.fixture(scope="module", params=["paper_yx", "planar4", "spatial6_xyz", "spatial6_zx"])
def arm(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp(request.param)
    if request.param == "paper_yx":
        return load_arm_model(task_axes=("y", "x"))
    if request.param == "planar4":
        return load_chain(tmp, PLANAR4, ("x", "y"), "planar4")
    axes = ("x", "y", "z") if request.param == "spatial6_xyz" else ("z", "x")
    return load_chain(tmp, SPATIAL6, axes, "spatial6")


def test_terms_equal_reference_along_a_motion(arm):
    rng = np.random.default_rng(5)
    fast = IdicTerms(arm)
    kappa = ImpedanceGains().kappa
    (q, dq), = well_conditioned_states(arm, 1, seed=6, min_sigma=0.2, speed=1.0)
    V_fast = V_ref = None
    for _ in range(25):
        ets, x, m_value, dx_Nd, ddx_Nd = fast.compute(q, dq, V_fast, kappa)
        terms = robot_terms(arm, q, dq)
        ref = decompose(terms, terms.H, terms.dH, V_ref)
        assert ets.V.shape == (arm.n, arm.r)
        for name in ("V", "dV", "dx_N", "h_N", "Lambda", "Lambda_N", "H", "n", "h", "dx", "J"):
            np.testing.assert_allclose(getattr(ets, name), getattr(ref, name), rtol=1e-9, atol=1e-10)
        np.testing.assert_allclose(x, terms.x, atol=1e-14)
        assert m_value == pytest.approx(manipulability(terms.J), rel=1e-12)
        np.testing.assert_allclose(
            dx_Nd,
            null_velocity_reference_from(ref.Lambda_N, ref.V, manipulability_gradient(arm, q), kappa),
            rtol=1e-9,
            atol=1e-12,
        )
        np.testing.assert_allclose(
            ddx_Nd, null_acceleration_reference(arm, q, dq, ref.V, kappa), rtol=1e-3, atol=1e-6
        )
        # without the secondary task the null references are zero, the rest unchanged
        ets_0, _, _, dx_Nd_0, ddx_Nd_0 = fast.compute(q, dq, V_fast, kappa, secondary_task=False)
        np.testing.assert_array_equal(dx_Nd_0, np.zeros(arm.r))
        np.testing.assert_array_equal(ddx_Nd_0, np.zeros(arm.r))
        np.testing.assert_allclose(ets_0.h_N, ets.h_N, rtol=1e-14, atol=1e-14)
        V_fast, V_ref = ets.V, ref.V
        q = q + 0.01 * dq
        dq = dq + 0.05 * rng.normal(size=arm.n)


def test_arm_at_rest_has_zero_null_acceleration_reference(arm):
    (q, _), = well_conditioned_states(arm, 1, seed=7, min_sigma=0.2)
    ets, _, _, dx_Nd, ddx_Nd = IdicTerms(arm).compute(q, np.zeros(arm.n), None, 100.0)
    np.testing.assert_array_equal(ddx_Nd, np.zeros(arm.r))
    np.testing.assert_array_equal(ets.h_N, np.zeros(arm.r))
    assert np.all(np.isfinite(dx_Nd))
