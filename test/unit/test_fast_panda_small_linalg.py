"""The compiled helpers added for the Panda's tick equal their numpy meaning: the back substitution
L^T X = B and the G-orthonormal polar factor A (A^T G A)^-1/2 (V^T G V = I, and the G-closest
such basis to A: A^T G V symmetric positive definite)."""

import numpy as np
import pytest

from ddarm_idic.core.small_linalg import IMPLEMENTATIONS, LinAlgError, weighted_orthonormal_polar

RNG = np.random.default_rng(77)


def spd(n):
    A = RNG.normal(size=(n, n))
    return A @ A.T + 0.1 * np.eye(n)


@pytest.mark.parametrize("n", range(1, 8))
def test_lower_transposed_solve(n):
    L = np.linalg.cholesky(spd(n))
    B = RNG.normal(size=(n, 3))
    for version in ("loops", "numpy"):
        np.testing.assert_allclose(IMPLEMENTATIONS["lower_t_solve"][version](L, B), np.linalg.solve(L.T, B),
                                   rtol=1e-10, atol=1e-12)
    with pytest.raises(ValueError):
        IMPLEMENTATIONS["lower_t_solve"]["loops"](L, np.ones((n + 1, 2)))


@pytest.mark.parametrize("n, r", [(7, 1), (7, 4), (3, 2), (5, 5)])
def test_weighted_polar(n, r):
    G, A = spd(n), RNG.normal(size=(n, r))
    V = weighted_orthonormal_polar(A, G)
    np.testing.assert_allclose(V.T @ G @ V, np.eye(r), atol=1e-11)
    S = A.T @ G @ V
    np.testing.assert_allclose(S, S.T, atol=1e-11)
    assert np.linalg.eigvalsh(0.5 * (S + S.T)).min() > 0.0
    w, U = np.linalg.eigh(A.T @ G @ A)
    np.testing.assert_allclose(V, A @ (U / np.sqrt(w)) @ U.T, atol=1e-10)
    with pytest.raises(LinAlgError):
        weighted_orthonormal_polar(np.zeros((n, r)), G)
