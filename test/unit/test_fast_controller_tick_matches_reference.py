"""IdicController's one-call tick (terms + eqs. 28-29 compiled together) equals the reference.

The reference is written out here in numpy from the reference decomposition
(robot_terms + decompose with W = H + the manipulability functions):
    tau_P = J^T {Lambda [x_d'' - h] + B_d e' + K_d e + (1 - alpha) f}     (28)
    tau_N = H V [x_Nd'' + beta_N e_N' - h_N]                            (29)
    tau   = clip(tau_P + tau_N + n, -limits, limits)                      (24)
and every ControlOutput field is compared, along a motion, with and without the
secondary task, on the paper's arm, a 4-joint planar arm and a 6-joint spatial arm.
x_Nd'' is the one input taken from IdicTerms: it is a finite difference (forward there,
central in the reference; the two are compared in test_fast_idic_terms_generic_sizes).
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.controller import IdicController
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


@pytest.fixture(scope="module", params=["paper", "planar4", "spatial6_xyz"])
def arm(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp(request.param)
    if request.param == "paper":
        return load_arm_model()
    if request.param == "planar4":
        return load_chain(tmp, PLANAR4, ("x", "y"), "planar4")
    return load_chain(tmp, SPATIAL6, ("x", "y", "z"), "spatial6")


def gains_for(arm, rng):
    m = arm.m
    A = rng.normal(size=(m, m))
    return ImpedanceGains(
        alpha=0.6, Bd=40.0 * np.eye(m) + A @ A.T, Kd=np.diag(rng.uniform(500, 1000, m)),
        beta_N=15.0, kappa=80.0,
    )


def reference_tick(arm, q, dq, f, reference, gains, V_previous, limits, secondary):
    terms = robot_terms(arm, q, dq)
    ets = decompose(terms, terms.H, terms.dH, V_previous)
    if secondary:
        dx_Nd = null_velocity_reference_from(ets.Lambda_N, ets.V, manipulability_gradient(arm, q), gains.kappa)
        ddx_Nd = IdicTerms(arm).compute(q, dq, V_previous, gains.kappa)[4]
        central = null_acceleration_reference(arm, q, dq, ets.V, gains.kappa)
        np.testing.assert_allclose(ddx_Nd, central, rtol=1e-3, atol=1e-6)
    else:
        dx_Nd = ddx_Nd = np.zeros(arm.r)
    e, de = reference.x - terms.x, reference.dx - terms.dx
    f_P = ets.Lambda @ (reference.ddx - terms.h) + gains.Bd @ de + gains.Kd @ e + (1 - gains.alpha) * f
    tau_P = terms.J.T @ f_P
    tau_N = terms.H @ ets.V @ (ddx_Nd + gains.beta_N * (dx_Nd - ets.dx_N) - ets.h_N)
    tau = tau_P + tau_N + terms.n
    return {
        "tau": np.clip(tau, -limits, limits), "tau_unclipped": tau, "x": terms.x, "dx": terms.dx,
        "e": e, "de": de, "dx_N": ets.dx_N, "dx_Nd": dx_Nd, "manipulability": manipulability(terms.J),
        "f": f, "V": ets.V,
    }


@pytest.mark.parametrize("secondary", [True, False])
def test_tick_equals_reference_along_a_motion(arm, secondary):
    rng = np.random.default_rng(31)
    gains = gains_for(arm, rng)
    (q, dq), = well_conditioned_states(arm, 1, seed=32, min_sigma=0.2, speed=1.0)
    controller = IdicController(arm, gains)
    V_previous = None
    clipped = 0
    for _ in range(20):
        x = robot_terms(arm, q, dq).x
        reference = TaskReference(x + rng.normal(scale=0.01, size=arm.m), rng.normal(size=arm.m),
                                  rng.normal(size=arm.m))
        f = rng.normal(scale=20.0, size=arm.m)
        unlimited = reference_tick(arm, q, dq, f, reference, gains, V_previous, np.inf, secondary)
        # limits that clip about half of the joints
        limits = np.abs(unlimited["tau_unclipped"]) * np.where(rng.random(arm.n) < 0.5, 0.5, 2.0) + 1e-6
        controller.torque_limits = limits
        out = controller.compute(q, dq, f, reference, secondary_task=secondary)
        expected = reference_tick(arm, q, dq, f, reference, gains, V_previous, limits, secondary)
        scale = np.abs(expected["tau_unclipped"]).max()
        np.testing.assert_allclose(out.tau_unclipped, expected["tau_unclipped"], rtol=0, atol=1e-8 * scale)
        np.testing.assert_allclose(out.tau, expected["tau"], rtol=0, atol=1e-8 * scale)
        for name in ("x", "dx", "e", "de", "dx_N", "dx_Nd", "f"):
            np.testing.assert_allclose(getattr(out, name), expected[name], rtol=1e-9, atol=1e-10)
        assert out.manipulability == pytest.approx(expected["manipulability"], rel=1e-12)
        np.testing.assert_allclose(controller.previous_V, expected["V"], rtol=1e-9, atol=1e-10)
        clipped += int(np.any(np.abs(out.tau_unclipped) > limits))
        V_previous = expected["V"]
        q = q + 0.01 * dq
        dq = dq + 0.05 * rng.normal(size=arm.n)
    assert clipped > 0


def test_outputs_are_fresh_arrays_each_tick(arm):
    """Callers keep outputs (recorders, the previous basis): a later tick must not overwrite them."""
    controller = IdicController(arm, gains_for(arm, np.random.default_rng(34)))
    (q, dq), = well_conditioned_states(arm, 1, seed=33, min_sigma=0.2)
    reference = TaskReference(robot_terms(arm, q, dq).x, np.zeros(arm.m), np.zeros(arm.m))
    first = controller.compute(q, dq, np.zeros(arm.m), reference)
    kept = {name: np.copy(getattr(first, name)) for name in ("tau", "x", "dx", "e", "de", "dx_N", "dx_Nd")}
    V_first = controller.previous_V.copy()
    controller.compute(q + 0.1, -dq, np.ones(arm.m), reference)
    for name, value in kept.items():
        np.testing.assert_array_equal(getattr(first, name), value)
    assert not np.allclose(controller.previous_V, V_first)
