"""The compiled W = H tick equals the reference functions on the Panda, step by step along a motion.

Pose (m = 6, r = 1) and position (m = 3, r = 4) tasks, V Euclidean- or H-orthonormal, each
secondary objective: V, V', x_N', h_N, Lambda, Lambda_N, h, x' of IdicTerms against
robot_terms + decompose, x_Nd' against the objective's reference gradient, x_Nd'' against the
central difference of the reference (both are differences: loose tolerance), the tick's
task error against log(R_d R^T), and the tick's torque against the reference law (eq. 23 with
W = H, which is eqs. 28-29) on the reference terms.
"""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.laws import ImpedanceGains, TaskReference, extended_impedance_torque
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.decomposition import decompose
from ddarm_idic.core.idic_terms import IdicTerms
from ddarm_idic.core.objectives.manipulability import manipulability
from ddarm_idic.core.null_reference import (
    null_acceleration_reference,
    null_velocity_reference_from,
)
from ddarm_idic.core.objectives import OBJECTIVES, objective_gradient
from ddarm_idic.core.task import task_error
from ddarm_idic.core.terms import robot_terms
from panda_cases import BASES, TASKS, panda, random_configurations

CASES = [(t, b, o) for t in TASKS for b in BASES for o in OBJECTIVES]


def gains_for(arm):
    return ImpedanceGains(Bd=40.0 * np.eye(arm.m), Kd=500.0 * np.eye(arm.m), kappa=2.0)


@pytest.mark.parametrize("task, basis, objective", CASES)
def test_terms_and_torque_equal_reference_along_a_motion(task, basis, objective):
    arm = panda(task)
    rng = np.random.default_rng(3)
    q = random_configurations(arm, 1, seed=21)[0]
    dq = rng.normal(scale=0.5, size=arm.n)
    fast = IdicTerms(arm, basis, objective)
    gains = gains_for(arm)
    controller = IdicController(arm, gains, basis=basis, objective=objective)
    weighted = basis == "weighted"
    V_fast = V_ref = None
    axes = np.ascontiguousarray(arm.task_axes, dtype=np.int64)
    for _ in range(25):
        ets, x, m_value, dx_Nd, ddx_Nd = fast.compute(q, dq, V_fast, gains.kappa)
        terms = robot_terms(arm, q, dq)
        ref = decompose(terms, terms.H, terms.dH, V_ref, basis)
        for name in ("V", "dV", "dx_N", "h_N", "Lambda", "Lambda_N", "H", "n", "h", "dx"):
            np.testing.assert_allclose(getattr(ets, name), getattr(ref, name), rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(x, terms.x, atol=1e-14)
        assert m_value == pytest.approx(manipulability(terms.J), rel=1e-10)
        grad = objective_gradient(objective, arm, q)
        np.testing.assert_allclose(dx_Nd, null_velocity_reference_from(ref.Lambda_N, ref.V, grad, gains.kappa),
                                   rtol=1e-8, atol=1e-10)
        ref_ddx_Nd = null_acceleration_reference(arm, q, dq, ref.V, gains.kappa, objective, weighted)
        np.testing.assert_allclose(ddx_Nd, ref_ddx_Nd, rtol=2e-3, atol=1e-5 * max(1.0, np.abs(ref_ddx_Nd).max()))
        # the whole tick against the reference law on the reference terms
        R_d = pin.exp3(rng.normal(scale=0.1, size=3)) @ terms.R
        reference = TaskReference(terms.x + rng.normal(scale=0.01, size=len(terms.x)),
                                  rng.normal(scale=0.2, size=arm.m), rng.normal(scale=1.0, size=arm.m), R_d)
        f = np.zeros(arm.m)
        f[:3] = rng.normal(scale=10.0, size=3)
        controller.previous_V = V_fast
        out = controller.compute(q, dq, f, reference)
        e = task_error(axes, terms.p, terms.R, reference.x, R_d)
        np.testing.assert_allclose(out.e, e, atol=1e-13)
        tau_ref = extended_impedance_torque(ref, terms.x, reference, dx_Nd, ddx_Nd, f, gains, e=e).tau
        np.testing.assert_allclose(out.tau_unclipped, tau_ref, rtol=1e-8, atol=1e-8)
        if arm.has_orientation:
            np.testing.assert_allclose(out.rotation, terms.R, atol=1e-15)
        V_fast, V_ref = ets.V, ref.V
        q = q + 0.01 * dq
        dq = dq + 0.05 * rng.normal(size=arm.n)


def test_pose_reference_needs_a_rotation():
    arm = panda("pose")
    controller = IdicController(arm)
    q = random_configurations(arm, 1, seed=2)[0]
    with pytest.raises(ValueError, match="rotation"):
        controller.compute(q, np.zeros(arm.n), np.zeros(arm.m),
                           TaskReference(np.zeros(3), np.zeros(6), np.zeros(6)))
    with pytest.raises(ValueError, match="objective"):
        IdicController(arm, objective="comfort")
    with pytest.raises(ValueError, match="basis"):
        IdicController(arm, basis="polar")
