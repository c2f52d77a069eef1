"""The explicit-loop helpers (compiled when numba is there) equal their numpy versions.

Random sizes 1..7, every helper of ``small_linalg.IMPLEMENTATIONS``; the loop versions
also reject what numpy rejects: mismatched shapes, matrices that are not positive definite.
"""

import importlib.util
import os

import numpy as np
import pytest

from ddarm_idic.core import small_linalg
from ddarm_idic.core.small_linalg import IMPLEMENTATIONS, LinAlgError, orthonormal_polar

RNG = np.random.default_rng(2024)
SIZES = [(a, b, c) for a, b, c in RNG.integers(1, 8, size=(12, 3))]


def spd(n, rng):
    A = rng.normal(size=(n, n))
    return A @ A.T + 0.1 * np.eye(n)


def loops(name):
    return IMPLEMENTATIONS[name]["loops"]


def numpy_version(name):
    return IMPLEMENTATIONS[name]["numpy"]


def test_jit_is_on_exactly_when_numba_is_importable_and_not_disabled():
    disabled = os.environ.get(small_linalg.NO_JIT_ENV, "").strip().lower() not in ("", "0", "false", "no")
    available = importlib.util.find_spec("numba") is not None
    assert small_linalg.JIT_ENABLED == (available and not disabled)
    if small_linalg.JIT_ENABLED:
        assert hasattr(loops("mat_mul"), "py_func")  # a numba dispatcher
        assert small_linalg.mat_mul is loops("mat_mul")
    else:
        assert small_linalg.mat_mul is numpy_version("mat_mul")


@pytest.mark.parametrize("rows, inner, cols", SIZES)
def test_products(rows, inner, cols):
    A, B = RNG.normal(size=(rows, inner)), RNG.normal(size=(inner, cols))
    x, y = RNG.normal(size=inner), RNG.normal(size=rows)
    np.testing.assert_allclose(loops("mat_mul")(A, B), A @ B, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(loops("mat_t_mul")(A.T.copy(), B), A @ B, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(loops("mat_vec")(A, x), A @ x, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(loops("mat_t_vec")(A, y), A.T @ y, rtol=1e-13, atol=1e-13)
    S = RNG.normal(size=(rows, rows))
    np.testing.assert_array_equal(loops("plus_transpose")(S), S + S.T)
    for name, args in (("mat_mul", (A, B)), ("mat_vec", (A, x)), ("mat_t_vec", (A, y))):
        np.testing.assert_allclose(loops(name)(*args), numpy_version(name)(*args), rtol=1e-13, atol=1e-13)


def test_products_reject_mismatched_shapes():
    A, B = np.ones((2, 3)), np.ones((2, 3))
    for name, args in (
        ("mat_mul", (A, B)), ("mat_t_mul", (A, np.ones((3, 1)))),
        ("mat_vec", (A, np.ones(2))), ("mat_t_vec", (A, np.ones(3))),
    ):
        for version in (loops(name), numpy_version(name)):
            with pytest.raises(ValueError):
                version(*args)


@pytest.mark.parametrize("n", range(1, 8))
def test_cholesky_solve_and_inverses(n):
    A = spd(n, RNG)
    L = loops("cholesky")(A)
    np.testing.assert_allclose(L, np.linalg.cholesky(A), rtol=1e-12, atol=1e-13)
    assert np.all(np.triu(L, 1) == 0.0)
    B = RNG.normal(size=(n, 3))
    np.testing.assert_allclose(loops("lower_solve")(L, B), np.linalg.solve(L, B), rtol=1e-10, atol=1e-12)
    inverse = np.linalg.inv(A)
    scale = np.abs(inverse).max()
    np.testing.assert_allclose(loops("cholesky_inverse")(L), inverse, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(numpy_version("cholesky_inverse")(L), inverse, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(loops("spd_inverse")(A), inverse, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("n", range(1, 7))
def test_not_positive_definite_is_a_linalg_error(n):
    A = spd(n, RNG)
    w, U = np.linalg.eigh(A)
    w[0] = -abs(w[0])  # one negative eigenvalue
    indefinite = (U * w) @ U.T
    for name in ("cholesky", "spd_inverse", "inverse_sqrt_spd"):
        with pytest.raises(LinAlgError):
            loops(name)(indefinite)
    for name in ("cholesky", "inverse_sqrt_spd"):
        with pytest.raises(LinAlgError):
            numpy_version(name)(indefinite)
    with pytest.raises(LinAlgError):
        loops("cholesky")(np.full((n, n), np.nan))


@pytest.mark.parametrize("r", range(1, 8))
def test_symmetric_eigen_and_inverse_square_root(r):
    S = spd(r, RNG)
    w, U = loops("symmetric_eigen")(S)
    np.testing.assert_allclose(U.T @ U, np.eye(r), atol=1e-13)
    np.testing.assert_allclose((U * w) @ U.T, S, rtol=0, atol=1e-12 * np.abs(S).max())
    np.testing.assert_allclose(np.sort(w), np.linalg.eigvalsh(S), rtol=1e-12, atol=1e-13)
    root = loops("inverse_sqrt_spd")(S)
    np.testing.assert_allclose(root @ S @ root, np.eye(r), atol=1e-10)
    np.testing.assert_allclose(root, numpy_version("inverse_sqrt_spd")(S), rtol=1e-10, atol=1e-12)


def test_symmetric_eigen_with_repeated_and_diagonal_matrices():
    for S in (np.eye(4), np.diag([3.0, 1.0, 2.0]), 2.0 * np.ones((3, 3)) + np.eye(3)):
        w, U = loops("symmetric_eigen")(S)
        np.testing.assert_allclose((U * w) @ U.T, S, atol=1e-13)
        np.testing.assert_allclose(np.sort(w), np.linalg.eigvalsh(S), atol=1e-13)


@pytest.mark.parametrize("n, r", [(3, 1), (4, 2), (6, 3), (7, 5), (5, 5), (2, 1)])
def test_orthonormal_polar_is_the_closest_orthonormal_basis(n, r):
    A = RNG.normal(size=(n, r))
    U, _, Wt = np.linalg.svd(A, full_matrices=False)
    np.testing.assert_allclose(orthonormal_polar(A), U @ Wt, atol=1e-12)
    with pytest.raises(LinAlgError):
        orthonormal_polar(np.zeros((n, r)))
