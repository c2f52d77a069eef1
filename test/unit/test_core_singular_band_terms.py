"""The singular band of the compiled W = H terms (docs/equations.md, "Singular and unreachable
poses") against independent numpy derivations from the SVD J = U diag(sigma) V^T: inside the band
(sigma_min < sigma_0) lambda^2 = sigma_0^2 (1 - (sigma_min / sigma_0)^2)^2, the law's inertia is
(J H^-1 J^T + lambda^2 n / tr(H) I)^-1, V' uses the damped inverse sum sigma / (sigma^2 +
lambda^2) v u^T (Euclidean basis) or H^-1 J^T Lambda_damped (H-orthonormal basis), n gains
-beta_N Q H Q q' (Q = sum lambda^2 / (sigma^2 + lambda^2) v v^T) and K_uu (sigma_0 - sigma_min)
grad sigma_min (grad by central differences of the SVD), the null reference is (1 - w)^3 of
its own (w = lambda^2 / sigma_0^2), V stays the exact one (J V = 0); sigma_min and lambda^2 are
reported.  Outside the band every output is bit for bit the one without the band."""

import numpy as np
import pytest

from ddarm_idic.core.idic_terms import IdicTerms
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.robots import load_named_arm

SIGMA0 = 0.2
BETA = 20.0
K = np.diag([900.0, 700.0, 500.0])


def sigma_min(arm, q):
    return np.linalg.svd(jacobian(arm, q), compute_uv=False).min()


def terms(arm, basis, threshold, q, dq, V_prev):
    t = IdicTerms(arm, basis)
    t.singular_threshold, t.singular_rate = threshold, BETA
    t.singular_stiffness = np.ascontiguousarray(K[: arm.m, : arm.m])
    out = t.compute(q, dq, V_prev, 100.0)
    return out, t.diagnostics.copy()


CASES = [
    ("planar", "euclidean", np.array([0.1, -0.2, -0.12]), np.array([0.4, -0.6, 0.9])),
    ("panda", "weighted", np.array([0.016, 0.77, 0.018, -0.945, 0.012, 2.549, 0.976]),
     np.array([0.2, -0.4, 0.3, 0.9, -0.5, 0.3, 0.7])),
]


def arm_of(name):
    return load_arm_model() if name == "planar" else load_named_arm("panda", "position")


@pytest.mark.parametrize("name, basis, q, dq", CASES)
def test_inside_the_band_against_the_svd(name, basis, q, dq):
    arm = arm_of(name)
    J = jacobian(arm, q)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    assert s.min() < SIGMA0
    (ets0, _x, _m, dxNd0, _), _ = terms(arm, basis, 0.0, q, dq, None)
    V_prev = ets0.V
    (ets0, _x, _m, dxNd0, _), _ = terms(arm, basis, 0.0, q, dq, V_prev)
    (ets, _x, _m, dxNd, _), diag = terms(arm, basis, SIGMA0, q, dq, V_prev)
    lam2 = (SIGMA0 * (1.0 - (s.min() / SIGMA0) ** 2)) ** 2
    np.testing.assert_allclose(diag, [s.min(), lam2], rtol=1e-9)
    H = ets.H
    A = J @ np.linalg.solve(H, J.T)
    mu = lam2 * arm.n / np.trace(H)
    np.testing.assert_allclose(ets.Lambda, np.linalg.inv(A + mu * np.eye(arm.m)), rtol=1e-9)
    # V: the exact null space, as without the band
    np.testing.assert_allclose(ets.V, ets0.V, atol=1e-12)
    np.testing.assert_allclose(J @ ets.V, 0.0, atol=1e-12)
    # V' with the damped inverse
    eps = 1e-6
    dJ = (jacobian(arm, q + eps * dq) - jacobian(arm, q - eps * dq)) / (2 * eps)
    if basis == "euclidean":
        J_damped = Vt.T @ np.diag(s / (s ** 2 + lam2)) @ U.T
        dV = -J_damped @ dJ @ ets.V
    else:
        Lambda_d = np.linalg.inv(A + mu * np.eye(arm.m))
        J_H_damped = np.linalg.solve(H, J.T) @ Lambda_d
        # V' = -J_H^+ J' V - 1/2 V V^T H' V: the second term is the band's own as without it
        dV = ets0.dV + (np.linalg.solve(H, J.T) @ np.linalg.inv(A) - J_H_damped) @ dJ @ ets.V
    np.testing.assert_allclose(ets.dV, dV, atol=1e-6 * max(1.0, np.abs(dV).max()))
    # n: the lost directions damped, and sprung back toward sigma_0
    Q = Vt.T @ np.diag(lam2 / (s ** 2 + lam2)) @ Vt
    u = U[:, np.argmin(s)]
    grad = np.array([(sigma_min(arm, q + eps * e) - sigma_min(arm, q - eps * e)) / (2 * eps)
                     for e in np.eye(arm.n)])
    k = u @ K[: arm.m, : arm.m] @ u
    expected = -BETA * Q @ H @ Q @ dq + k * (SIGMA0 - s.min()) * grad
    np.testing.assert_allclose(ets.n - ets0.n, expected, atol=1e-6 * np.abs(expected).max())
    # the null reference faded
    w = lam2 / SIGMA0 ** 2
    np.testing.assert_allclose(dxNd, (1.0 - w) ** 3 * dxNd0, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("name, basis", [("planar", "euclidean"), ("panda", "weighted")])
def test_outside_the_band_bit_for_bit_the_tick_without_it(name, basis):
    arm = arm_of(name)
    q = np.array([1.4265, -2.199, -1.1685]) if name == "planar" else np.array(
        [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    dq = np.linspace(0.3, -0.4, arm.n)
    assert sigma_min(arm, q) > SIGMA0
    (ets0, x0, m0, dxNd0, ddxNd0), _ = terms(arm, basis, 0.0, q, dq, None)
    (ets, x, m, dxNd, ddxNd), diag = terms(arm, basis, SIGMA0, q, dq, None)
    for field in ("J", "H", "n", "Lambda", "V", "dV", "dx", "dx_N", "h", "h_N", "Lambda_N"):
        assert np.array_equal(getattr(ets, field), getattr(ets0, field)), field
    assert np.array_equal(dxNd, dxNd0) and np.array_equal(ddxNd, ddxNd0) and m == m0
    assert diag[1] == 0.0 and diag[0] == pytest.approx(sigma_min(arm, q), rel=1e-9)
