"""The null basis V of the Panda is transported continuously along long motions (eq. 8's smoothness).

For the pose task (r = 1) and the position task (r = 4), V Euclidean- or H-orthonormal, along
12 s of a smooth joint motion sampled at the 250 Hz control rate:

* J V = 0 and V^T G V = I at every tick (G = I or H);
* no sign flip or rotation within the null space between ticks: V_k^T G_{k+1} V_{k+1} is
  symmetric positive definite (the transport is the G-closest basis), with eigenvalues near 1;
  the motion starts at a symmetric posture (q1 = q3 = q5 = 0) where the last joints'
  columns are nearly dependent on N(J), so the first basis is the SVD's;
* V_{k+1} - V_k = dt V'_k + O(dt^2), V' = -J_G^+ J' V - (1/2) V V^T G' V;
* the transported basis follows the solution of the ODE V' = f(q, q', V) integrated with
  20 midpoint substeps per tick: the tick-to-tick transport adds no rotation of its own;
* the fast path (IdicTerms) transports exactly as the reference null_space_basis.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import null_space_basis, null_space_basis_derivative
from ddarm_idic.core.idic_terms import IdicTerms
from ddarm_idic.core.terms import robot_terms
from panda_cases import BASES, TASKS, panda, smooth_motion

DT = 0.004
STEPS = 3000  # 12 s
Q0 = np.array([0.0, -0.3, 0.0, -1.8, 0.0, 1.6, 0.6])


def basis_rate(arm, q, dq, V, basis):
    terms = robot_terms(arm, q, dq)
    if basis == "weighted":
        return null_space_basis_derivative(terms.J, terms.dJ, V, terms.H, terms.dH)
    return null_space_basis_derivative(terms.J, terms.dJ, V)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("basis", BASES)
def test_transport_along_a_long_motion(task, basis):
    arm = panda(task)
    q, dq = smooth_motion(arm, Q0, STEPS, DT, seed=4)
    fast = IdicTerms(arm, basis)
    V = V_ref = None
    worst_asymmetry, smallest_eigenvalue, worst_second_order = 0.0, np.inf, 0.0
    previous = None
    for k in range(STEPS):
        ets = fast.compute(q[k], dq[k], V, 100.0, secondary_task=False)[0]
        terms = robot_terms(arm, q[k], dq[k])
        G = terms.H if basis == "weighted" else np.eye(arm.n)
        V_ref = null_space_basis(terms.J, V_ref, terms.H if basis == "weighted" else None)
        np.testing.assert_allclose(ets.V, V_ref, atol=1e-9)
        np.testing.assert_allclose(terms.J @ ets.V, 0.0, atol=1e-11)
        np.testing.assert_allclose(ets.V.T @ G @ ets.V, np.eye(arm.r), atol=1e-11)
        if previous is not None:
            V_prev, dV_prev = previous
            S = V_prev.T @ G @ ets.V
            worst_asymmetry = max(worst_asymmetry, np.abs(S - S.T).max())
            smallest_eigenvalue = min(smallest_eigenvalue, np.linalg.eigvalsh(0.5 * (S + S.T)).min())
            worst_second_order = max(worst_second_order, np.abs(ets.V - V_prev - DT * dV_prev).max())
        previous = (ets.V, ets.dV)
        V = ets.V
    assert worst_asymmetry < 1e-10  # no rotation within the null space between ticks
    # no flip, no jump: for G = I the eigenvalues are cosines of the angles turned in one tick;
    # for G = H they also carry the change of H over the tick (1 + O(dt))
    assert smallest_eigenvalue > 0.95
    assert worst_second_order < 50 * DT**2  # V_{k+1} = V_k + dt V'_k + O(dt^2)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("basis", BASES)
def test_transport_follows_the_basis_ode(task, basis):
    arm = panda(task)
    ticks, substeps = 250, 20  # 1 s
    q, dq = smooth_motion(arm, Q0, ticks * substeps + 1, DT / substeps, seed=9)
    terms = robot_terms(arm, q[0], dq[0])
    metric = terms.H if basis == "weighted" else None
    V_ode = V_tick = null_space_basis(terms.J, None, metric)
    h = DT / substeps
    for k in range(ticks * substeps):  # midpoint rule on V' = f(q, q', V)
        V_mid = V_ode + 0.5 * h * basis_rate(arm, q[k], dq[k], V_ode, basis)
        q_mid, dq_mid = 0.5 * (q[k] + q[k + 1]), 0.5 * (dq[k] + dq[k + 1])
        V_ode = V_ode + h * basis_rate(arm, q_mid, dq_mid, V_mid, basis)
        if (k + 1) % substeps == 0:
            terms = robot_terms(arm, q[k + 1], dq[k + 1])
            V_tick = null_space_basis(terms.J, V_tick, terms.H if basis == "weighted" else None)
    moved = np.abs(V_tick - null_space_basis(robot_terms(arm, q[0], dq[0]).J, None, metric)).max()
    assert moved > 0.005  # the basis did move over the motion (more than the tolerance below)
    # measured: 1e-8 .. 1e-7 for G = I (closest-basis transport is parallel transport to
    # second order), 1e-3 for G = H, r = 4 (first order: H changes within the tick), of a
    # basis that moved by 0.01 .. 0.25
    assert np.abs(V_tick - V_ode).max() < 1e-2 * moved
