"""Gain staging: validated runtime parameter changes, applied together at the next tick, and
the ramp of a changed payload (:class:`PayloadRamp`).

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
from ddarm_idic.core.payload import Payload, blend, payload_problem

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


def payload_check(field: str):
    """The check of ``payload_mass`` / ``payload_com`` / ``payload_inertia`` on its own (the
    other two at their neutral values): :func:`ddarm_idic.core.payload.payload_problem`."""
    def check(value):
        if field == "mass":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return f"must be a number, got {value!r}"
            return payload_problem(value, (0.0,) * 3, (0.0,) * 6)
        values = list(value)
        if not all(isinstance(v, float) for v in values):
            return f"must be numbers, got {values}"
        if field == "com":
            return payload_problem(0.0, values, (0.0,) * 6)
        return payload_problem(0.0, (0.0,) * 3, values)

    return check


class PayloadRamp:
    """A payload on ``carrier`` (:class:`ddarm_idic.core.payload.PayloadCarrier`) that moves to a
    new value over ``ramp_time`` s of tick time, C2: blend(start, target, 10u^3 - 15u^4 + 6u^5),
    u = (t - t0) / ramp_time, t0 the first tick after the change (0: at once)."""

    def __init__(self, carrier, payload: Payload, ramp_time: float = 0.0):
        self.carrier = carrier
        self.ramp_time = float(ramp_time)
        self.start = self.target = payload
        self._t0 = None
        carrier.set(payload)

    def change(self, payload: Payload):
        """A new target, ramped to from the payload on the model now."""
        self.start, self.target, self._t0 = self.carrier.payload, payload, None

    def at(self, t_ns: int) -> Payload:
        """The payload at tick time ``t_ns`` (the first call after a change starts the ramp)."""
        if self.start is self.target:
            return self.target
        if self._t0 is None:
            self._t0 = t_ns
        elif t_ns < self._t0:  # time went back (a restarted driver): blend on from where it is
            self.start, self._t0 = self.carrier.payload, t_ns
        T = self.ramp_time
        u = 1.0 if T <= 0.0 else min((t_ns - self._t0) * 1e-9 / T, 1.0)
        if u >= 1.0:
            self.start = self.target
            return self.target
        return blend(self.start, self.target, u * u * u * (10.0 + u * (-15.0 + 6.0 * u)))

    def apply(self, t_ns: int):
        """Put the payload of ``t_ns`` on the model (only when it changed)."""
        payload = self.at(t_ns)
        if payload != self.carrier.payload:
            self.carrier.set(payload)
