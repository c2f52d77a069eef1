"""Linear algebra for the tiny matrices of one control tick: compiled loops, or numpy.

Why: a control tick works on n x n, m x m and r x r matrices with n, m, r of a few
units.  At that size a numpy call costs 1-2 us of Python and dispatch overhead whatever
it computes (``np.linalg.inv`` of a 2 x 2 about 8 us on the project's machine), so a
tick written with numpy operators is dominated by ~50 such calls.  The same arithmetic
as plain loops compiled by numba takes nanoseconds per operation.  numba's own ``@``
and ``np.linalg`` are not used: they need SciPy's BLAS/LAPACK and still cost about a
microsecond per call on tiny arrays.

Each helper here has two implementations with the same meaning: explicit loops, which
:func:`kernel` compiles with numba (nopython, on-disk cache), and the numpy expression,
used when numba is not importable (a ROS install without it) or disabled with the
environment variable ``DDARM_IDIC_NO_JIT=1`` (read at import).  Functions written with
these helpers and decorated with :func:`jit` (the IDIC terms, the control law) are then
one source that runs compiled or as numpy.  ``IMPLEMENTATIONS`` keeps both versions of
every helper for the tests.  Sizes are generic: nothing assumes n = 3, m = 2 or r = 1.
Shapes are checked (compiled code has no bounds checks); a matrix that should be
symmetric positive definite and is not raises ``numpy.linalg.LinAlgError``.

Compiling all the kernels of a tick takes 10-15 s on the project's 2-core machine; the
machine code is cached on disk in ``ddarm_idic/core/__pycache__/numba-<digest>``, where
the digest covers the source of every module in :data:`COMPILED_MODULES` (numba itself
only notices changes to the file a function is defined in, not to the functions it
calls), so a later process loads it in about 0.2 s.  ``python -m
ddarm_idic.core.jit_warmup`` fills the cache ahead of a first run.  ``NUMBA_CACHE_DIR``,
when set, takes precedence (then only numba's own invalidation applies).
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numpy as np

NO_JIT_ENV = "DDARM_IDIC_NO_JIT"
# Modules of ddarm_idic.core with compiled functions (paths below core/, without .py).  numba's
# cache checks only the file a function is defined in, not the files of the functions it
# calls; keying the cache directory on the text of all of these makes any change to one
# recompile them all.
COMPILED_MODULES = (
    "small_linalg", "chain_derivatives", "task", "objectives/__init__", "objectives/joint_range",
    "objectives/joint_centre", "objectives/joint_limits", "idic_terms", "laws/idic",
)


def _load_numba():
    """The numba module, or None when it is not installed or disabled by ``DDARM_IDIC_NO_JIT``."""
    if os.environ.get(NO_JIT_ENV, "").strip().lower() not in ("", "0", "false", "no"):
        return None
    try:
        import numba
    except ImportError:  # e.g. a ROS install without numba: the numpy versions run
        return None
    return numba


_numba = _load_numba()
JIT_ENABLED = _numba is not None
LinAlgError = np.linalg.LinAlgError

# name -> {"loops": compiled (or, without numba, plain Python) loops, "numpy": numpy version}
IMPLEMENTATIONS: dict = {}


def _cache_dir() -> str | None:
    """``__pycache__/numba-<digest of COMPILED_MODULES>`` beside this file; None (numba's own
    locations) when the sources cannot be read.  numba falls back to its own locations too
    when the directory is not writable."""
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    try:
        for name in COMPILED_MODULES:
            digest.update((here / f"{name}.py").read_bytes())
    except OSError:
        return None
    return str(here / "__pycache__" / f"numba-{digest.hexdigest()[:16]}")


_CACHE_DIR = _cache_dir() if _numba is not None else None


def _compile(function):
    """numba.njit(cache=True), cached in ``_CACHE_DIR`` unless NUMBA_CACHE_DIR is set."""
    config = _numba.config
    user_dir = config.CACHE_DIR
    config.CACHE_DIR = user_dir or _CACHE_DIR  # read when the dispatcher's cache is created
    try:
        return _numba.njit(cache=True)(function)
    finally:
        config.CACHE_DIR = user_dir


def jit(function):
    """Compile ``function`` with numba when enabled; else return it unchanged (numpy helpers)."""
    return function if _numba is None else _compile(function)


def kernel(numpy_version):
    """Decorator for a helper written as loops: compiled loops with numba, else
    ``numpy_version``."""

    def choose(loops):
        compiled = loops if _numba is None else _compile(loops)
        IMPLEMENTATIONS[loops.__name__] = {"loops": compiled, "numpy": numpy_version}
        return numpy_version if _numba is None else compiled

    return choose


@jit
def _check_inner(size_a, size_b):
    if size_a != size_b:
        raise ValueError("matrix dimensions do not match")


# ---------------------------------------------------------------- products
@kernel(lambda A, B: A @ B)
def mat_mul(A, B):
    """A B."""
    _check_inner(A.shape[1], B.shape[0])
    rows, inner, cols = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((rows, cols))
    for i in range(rows):
        for k in range(inner):
            a = A[i, k]
            for j in range(cols):
                out[i, j] += a * B[k, j]
    return out


@kernel(lambda A, B: A.T @ B)
def mat_t_mul(A, B):
    """A^T B."""
    _check_inner(A.shape[0], B.shape[0])
    inner, rows, cols = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((rows, cols))
    for k in range(inner):
        for i in range(rows):
            a = A[k, i]
            for j in range(cols):
                out[i, j] += a * B[k, j]
    return out


@kernel(lambda A, x: A @ x)
def mat_vec(A, x):
    """A x."""
    _check_inner(A.shape[1], x.shape[0])
    rows, cols = A.shape
    out = np.zeros(rows)
    for i in range(rows):
        acc = 0.0
        for j in range(cols):
            acc += A[i, j] * x[j]
        out[i] = acc
    return out


@kernel(lambda A, x: A.T @ x)
def mat_t_vec(A, x):
    """A^T x."""
    _check_inner(A.shape[0], x.shape[0])
    rows, cols = A.shape
    out = np.zeros(cols)
    for i in range(rows):
        xi = x[i]
        for j in range(cols):
            out[j] += A[i, j] * xi
    return out


@kernel(lambda A: A + A.T)
def plus_transpose(A):
    """A + A^T."""
    n = A.shape[0]
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            out[i, j] = A[i, j] + A[j, i]
    return out


# ------------------------------------------------- symmetric positive definite
@kernel(np.linalg.cholesky)
def cholesky(A):
    """Lower-triangular L with A = L L^T; LinAlgError if A is not (numerically) positive
    definite."""
    n = A.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if not d > 0.0:  # also catches NaN
            raise LinAlgError("Matrix is not positive definite")
        ljj = math.sqrt(d)
        L[j, j] = ljj
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / ljj
    return L


@kernel(np.linalg.solve)
def lower_solve(L, B):
    """X with L X = B for lower-triangular L (forward substitution, column by column)."""
    _check_inner(L.shape[1], B.shape[0])
    n, cols = B.shape
    X = np.empty((n, cols))
    for c in range(cols):
        for i in range(n):
            s = B[i, c]
            for k in range(i):
                s -= L[i, k] * X[k, c]
            X[i, c] = s / L[i, i]
    return X


@jit
def _invert_lower_in_place(L):
    """L <- L^-1 for lower-triangular L (column by column: L^-1 is lower-triangular too)."""
    n = L.shape[0]
    for j in range(n):
        L[j, j] = 1.0 / L[j, j]
        for i in range(j + 1, n):
            s = 0.0
            for k in range(j, i):
                s -= L[i, k] * L[k, j]
            L[i, j] = s / L[i, i]


def _cholesky_inverse_numpy(L):
    L_inv = np.linalg.inv(L)
    return L_inv.T @ L_inv


@kernel(_cholesky_inverse_numpy)
def cholesky_inverse(L):
    """A^-1 from the Cholesky factor L of A: A^-1 = L^-T L^-1."""
    L_inv = L.copy()
    _invert_lower_in_place(L_inv)
    return mat_t_mul(L_inv, L_inv)


@kernel(np.linalg.inv)
def spd_inverse(A):
    """A^-1 of a symmetric positive definite A (through its Cholesky factor)."""
    L_inv = cholesky(A)
    _invert_lower_in_place(L_inv)
    return mat_t_mul(L_inv, L_inv)


@kernel(np.linalg.eigh)
def symmetric_eigen(S):
    """(w, U) with S = U diag(w) U^T for a symmetric S, by cyclic Jacobi rotations.

    Quadratically convergent; for the r x r matrices here (r of a few units) a handful
    of sweeps.  For r = 1 there is nothing to rotate: w = S[0, 0], U = [[1]].
    Eigenvalues are not sorted (numpy's are): only U diag(f(w)) U^T is used.
    """
    r = S.shape[0]
    A = S.copy()
    U = np.eye(r)
    for _sweep in range(60):
        off = 0.0
        scale = 0.0
        for p in range(r):
            scale += A[p, p] * A[p, p]
            for q in range(p + 1, r):
                off += A[p, q] * A[p, q]
        if off <= 1e-32 * scale or off == 0.0:
            break
        for p in range(r - 1):
            for q in range(p + 1, r):
                apq = A[p, q]
                if apq == 0.0:
                    continue
                theta = (A[q, q] - A[p, p]) / (2.0 * apq)
                if abs(theta) > 1e150:
                    t = 0.5 / theta
                else:
                    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                    if theta < 0.0:
                        t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(r):  # A <- A P (columns p, q)
                    akp, akq = A[k, p], A[k, q]
                    A[k, p] = c * akp - s * akq
                    A[k, q] = s * akp + c * akq
                for k in range(r):  # A <- P^T A (rows p, q)
                    apk, aqk = A[p, k], A[q, k]
                    A[p, k] = c * apk - s * aqk
                    A[q, k] = s * apk + c * aqk
                for k in range(r):  # U <- U P
                    ukp, ukq = U[k, p], U[k, q]
                    U[k, p] = c * ukp - s * ukq
                    U[k, q] = s * ukp + c * ukq
    w = np.empty(r)
    for p in range(r):
        w[p] = A[p, p]
    return w, U


def _inverse_sqrt_spd_numpy(S):
    w, U = np.linalg.eigh(S)
    if not np.all(w > 0.0):
        raise LinAlgError("Matrix is not positive definite")
    return (U / np.sqrt(w)) @ U.T


@kernel(_inverse_sqrt_spd_numpy)
def inverse_sqrt_spd(S):
    """S^-1/2 of a symmetric positive definite S: U diag(w^-1/2) U^T."""
    w, U = symmetric_eigen(S)
    r = w.shape[0]
    out = np.zeros((r, r))
    for k in range(r):
        if not w[k] > 0.0:
            raise LinAlgError("Matrix is not positive definite")
        scale = 1.0 / math.sqrt(w[k])
        for i in range(r):
            uik = U[i, k] * scale
            for j in range(r):
                out[i, j] += uik * U[j, k]
    return out


@jit
def orthonormal_polar(A):
    """A (A^T A)^-1/2: the matrix with orthonormal columns closest to A (polar factor).

    For one column this is A / |A| (computed so, without the eigen-decomposition).
    """
    if A.shape[1] == 1:
        norm = math.sqrt(np.sum(A * A))
        if not norm > 0.0:
            raise LinAlgError("Matrix is not positive definite")
        return A / norm
    return mat_mul(A, inverse_sqrt_spd(mat_t_mul(A, A)))


@jit
def weighted_orthonormal_polar(A, G):
    """A (A^T G A)^-1/2: the G-orthonormal basis (V^T G V = I) closest to A in the G metric.

    G is symmetric positive definite (n x n); with G = I this is :func:`orthonormal_polar`.
    For one column it is A / sqrt(a^T G a).
    """
    S = mat_t_mul(A, mat_mul(G, A))
    if A.shape[1] == 1:
        if not S[0, 0] > 0.0:
            raise LinAlgError("Matrix is not positive definite")
        return A / math.sqrt(S[0, 0])
    return mat_mul(A, inverse_sqrt_spd(S))


def _lower_t_solve_numpy(L, B):
    return np.linalg.solve(L.T, B)


@kernel(_lower_t_solve_numpy)
def lower_t_solve(L, B):
    """X with L^T X = B for lower-triangular L (back substitution on the upper-triangular L^T)."""
    _check_inner(L.shape[0], B.shape[0])
    n, cols = B.shape
    X = np.empty((n, cols))
    for c in range(cols):
        for i in range(n - 1, -1, -1):
            s = B[i, c]
            for k in range(i + 1, n):
                s -= L[k, i] * X[k, c]
            X[i, c] = s / L[i, i]
    return X


def _rotation_log_numpy(R):
    import pinocchio as pin  # only the numpy fallback needs it here

    return np.asarray(pin.log3(np.ascontiguousarray(R, dtype=float)), dtype=float).copy()


@kernel(_rotation_log_numpy)
def rotation_log(R):
    """log3(R): the rotation vector theta * a (|theta| <= pi) with R = exp([theta a]x).

    theta = atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2), accurate at every angle (acos of the
    trace loses half the digits near 0).  Away from pi the vector is
    theta / (2 sin theta) vee(R - R^T); within 0.3 rad of pi, where sin theta is small,
    the axis comes from the symmetric part (R + R^T)/2 - cos theta I = (1 - cos theta) a a^T
    and its sign from vee(R - R^T).
    """
    w0 = R[2, 1] - R[1, 2]
    w1 = R[0, 2] - R[2, 0]
    w2 = R[1, 0] - R[0, 1]
    s = 0.5 * math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    theta = math.atan2(s, c)
    out = np.empty(3)
    if theta < math.pi - 0.3:
        factor = 0.5 if s < 1e-300 else 0.5 * theta / s
        out[0] = factor * w0
        out[1] = factor * w1
        out[2] = factor * w2
        return out
    # near pi: B = (R + R^T)/2 - c I = (1 - c) a a^T
    k = 0
    for i in range(1, 3):
        if R[i, i] > R[k, k]:
            k = i
    one_minus_c = 1.0 - c
    akk = (R[k, k] - c) / one_minus_c
    ak = math.sqrt(akk if akk > 0.0 else 0.0)
    axis = np.empty(3)
    for j in range(3):
        if j == k:
            axis[j] = ak
        else:
            axis[j] = 0.5 * (R[j, k] + R[k, j]) / (one_minus_c * ak)
    if axis[0] * w0 + axis[1] * w1 + axis[2] * w2 < 0.0:
        for j in range(3):
            axis[j] = -axis[j]
    norm = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
    for j in range(3):
        out[j] = theta * axis[j] / norm
    return out
