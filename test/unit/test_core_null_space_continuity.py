"""V(q) is continuous along a motion: no sign flips, small steps, closest basis to the previous one.

* Along a closed joint-space loop through the workspace (kept away from
  singularities), V transported tick to tick never flips sign, each step is the
  size predicted by first-order transport (dV = -J^+ dJ V), and the basis comes
  back to where it started.  The null direction turns far along the path (it
  passes about 135 degrees away from its start), so continuity is not trivial.
* With ``previous``, V is the orthonormal null basis closest (Frobenius) to it:
  V^T previous is symmetric positive semi-definite (the polar-factor optimality
  condition) and no other rotation/reflection N Q of the null space is closer.
  Checked on random matrices with r = 1, 2, 3.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import null_space_basis
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.model import load_arm_model

ARM = load_arm_model()
SAMPLES = 1500


def loop_path():
    """q(s), s in [0, 1): a closed loop sweeping every joint by +-1.2..1.3 rad (sigma_min(J) > 0.08 m)."""
    s = np.arange(SAMPLES) / SAMPLES
    centre = np.array([0.3, -1.6, -1.2])
    amplitude = np.array([1.2, 1.3, 1.3])
    phase = np.array([0.0, 1.0, 2.0])
    harmonic = np.array([1, 2, 3])
    return centre + amplitude * np.sin(2 * np.pi * np.outer(s, harmonic) + phase)


def test_transported_basis_is_continuous_along_a_closed_loop():
    path = loop_path()
    Js = [jacobian(ARM, q) for q in path]
    sigma_min = min(np.linalg.svd(J, compute_uv=False)[-1] for J in Js)
    assert sigma_min > 0.05, "the test path must stay away from singular configurations"

    V = null_space_basis(Js[0])
    start = V
    farthest = 1.0
    for k in range(1, SAMPLES + 1):
        J_prev, J = Js[k - 1], Js[k % SAMPLES]
        V_new = null_space_basis(J, V)
        # no sign flip: the transported vector keeps pointing the same way
        assert (V_new * V).sum() > 0.99
        # step size matches first-order transport dV = -J^+ (J_new - J_prev) V
        predicted = np.linalg.norm(np.linalg.pinv(J_prev) @ ((J - J_prev) @ V))
        actual = np.linalg.norm(V_new - V)
        assert actual <= 1.1 * predicted + 1e-9
        # the default basis (generalized cross product, no previous) is continuous too
        assert (null_space_basis(J) * V_new).sum() > 0.99
        farthest = min(farthest, float((V_new * start).sum()))
        V = V_new
    # once around the loop the transported basis is back where it started
    np.testing.assert_allclose(V, start, atol=1e-8)
    assert farthest < -0.5, f"the path should turn V by more than 120 degrees (min cosine {farthest})"


@pytest.mark.parametrize("m, n", [(2, 3), (2, 4), (3, 6), (1, 4)])
def test_basis_with_previous_is_the_closest_orthonormal_null_basis(m, n):
    rng = np.random.default_rng(100 + 10 * m + n)
    r = n - m
    for _ in range(20):
        J = rng.normal(size=(m, n))
        previous = rng.normal(size=(n, r))
        V = null_space_basis(J, previous)
        assert np.abs(J @ V).max() < 1e-12
        np.testing.assert_allclose(V.T @ V, np.eye(r), atol=1e-12)
        S = V.T @ previous
        np.testing.assert_allclose(S, S.T, atol=1e-12)
        assert np.linalg.eigvalsh(0.5 * (S + S.T)).min() > -1e-12
        best = np.linalg.norm(V - previous)
        N = np.linalg.svd(J)[2][m:].T
        for _ in range(50):
            Q, _ = np.linalg.qr(rng.normal(size=(r, r)))  # random rotation or reflection
            assert np.linalg.norm(N @ Q - previous) >= best - 1e-12
