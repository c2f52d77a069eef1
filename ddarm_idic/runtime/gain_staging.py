"""Gain staging: validated runtime parameter changes, applied together at the next tick.

Decides whether a new gain is acceptable and when it takes effect.  The checks are
plain functions ``value -> None | reason`` (the node's set-parameters callback calls
them and rejects with the reason); accepted values are :meth:`GainStaging.stage`\\ d
and :meth:`GainStaging.take`\\ n by the next tick as one dict, so a tick never sees
half of a multi-parameter change.  :func:`gains_with` builds the new
:class:`~ddarm_idic.core.laws.ImpedanceGains` from the old ones and the
staged values.

ROS-free: plain values in.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from ddarm_idic.core.laws import ImpedanceGains

#: Sanity bound on the eigenvalues of Bd and Kd (N s/m, N/m) and on beta_N, kappa.
MAX_GAIN = 1e9


def gain_matrix(values, m: int):
    """(matrix, None) for a valid Bd/Kd value, else (None, reason).

    m*m values: the m x m matrix, row-major; m values: the diagonal.  The matrix must be
    finite, symmetric and positive definite, eigenvalues <= MAX_GAIN.
    """
    values = list(values)
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return None, "must be numbers"
    if not all(math.isfinite(v) for v in values):
        return None, f"must be finite, got {values}"
    if len(values) == m * m:
        matrix = np.array(values, dtype=float).reshape(m, m)
    elif len(values) == m:
        matrix = np.diag(np.array(values, dtype=float))
    else:
        return None, (
            f"must have {m * m} values (m x m, row-major) or {m} (the diagonal), got {len(values)}"
        )
    scale = max(1.0, float(np.abs(matrix).max()))
    if not np.allclose(matrix, matrix.T, rtol=0.0, atol=1e-9 * scale):
        return None, f"must be symmetric, got {values}"
    eig = np.linalg.eigvalsh(matrix)
    if eig[0] <= 0.0:
        return None, f"must be positive definite (eigenvalues {eig.tolist()})"
    if eig[-1] > MAX_GAIN:
        return None, f"eigenvalues must be <= {MAX_GAIN:g}, got {eig[-1]:g}"
    return matrix, None


def gain_check(m):
    return lambda value: gain_matrix(value, m)[1]


def gains_with(old: ImpedanceGains, staged: dict, m: int) -> ImpedanceGains:
    """The gains after a staged change (values already validated)."""
    return ImpedanceGains(
        alpha=staged.get("alpha", old.alpha),
        Bd=gain_matrix(staged["Bd"], m)[0] if "Bd" in staged else old.Bd,
        Kd=gain_matrix(staged["Kd"], m)[0] if "Kd" in staged else old.Kd,
        beta_N=staged.get("beta_N", old.beta_N),
        kappa=staged.get("kappa", old.kappa),
    )


class GainStaging:
    """Accepted values waiting for the next tick (the set-parameters service may run on
    another thread than the ticks: a lock keeps a change whole)."""

    def __init__(self):
        self._staged = {}
        self._lock = threading.Lock()

    def stage(self, values: dict):
        with self._lock:
            self._staged.update(values)

    def take(self) -> dict:
        """Everything staged since the last take (empty dict: nothing)."""
        if not self._staged:
            return {}
        with self._lock:
            staged, self._staged = self._staged, {}
        return staged
