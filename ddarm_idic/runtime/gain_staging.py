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


#: Gains that a change ramps (all of :class:`~ddarm_idic.core.laws.ImpedanceGains`).
RAMPED = ("alpha", "Bd", "Kd", "beta_N", "kappa")


def ramp_fraction(tau: float) -> float:
    """s(tau) = 3 tau^2 - 2 tau^3 on [0, 1] (0 before, 1 after): nondecreasing, s(0) = 0,
    s(1) = 1 exactly, s' = 0 at both ends (the command's rate starts and ends at zero)."""
    if tau <= 0.0:
        return 0.0
    if tau >= 1.0:
        return 1.0
    return tau * tau * (3.0 - 2.0 * tau)


def interpolated(start: ImpedanceGains, end: ImpedanceGains, s: float) -> ImpedanceGains:
    """(1 - s) start + s end, field by field (a field equal in both is kept as it is).  A convex
    combination of SPD matrices is SPD, of values in (0, 1] in (0, 1]: every ramped gain is
    valid; each entry moves monotonically from its start to its end."""
    values = {}
    for name in RAMPED:
        a, b = getattr(start, name), getattr(end, name)
        same = np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b
        values[name] = b if same else (1.0 - s) * a + s * b
    return ImpedanceGains(**values)


class GainRamp:
    """The gains of each tick: a new target is reached over ``ramp_time_ns`` of tick time (the
    tick stamps: sim time in lockstep, never the wall clock), along :func:`ramp_fraction`,
    starting at the first tick that sees it from the gains the tick before used.  A target set
    during a ramp restarts the ramp from there (the interpolated gains).  ``ramp_time_ns``
    applies to the ramps started after it is set; 0: the target at once (a step)."""

    def __init__(self, gains: ImpedanceGains, ramp_time_ns: int = 0):
        self.target = gains  # what the parameters say
        self.ramp_time_ns = int(ramp_time_ns)
        self._start = None  # gains at the start of the running ramp (None: no ramp)
        self._start_ns = None  # its start time (None: starts at the next tick)
        self._duration_ns = 0
        self.current = gains  # the gains of the last tick
        self._ticked = False

    @property
    def ramping(self) -> bool:
        return self._start is not None

    def set_target(self, gains: ImpedanceGains):
        """New target gains, from the next tick on (ramped unless ramp_time_ns is 0 or no tick
        has run yet: nothing to bump from)."""
        if self.ramp_time_ns <= 0 or not self._ticked:
            self.target = self.current = gains
            self._start = self._start_ns = None
            return
        self.target = gains
        self._start, self._start_ns = self.current, None  # from the gains in force
        self._duration_ns = self.ramp_time_ns

    def at(self, t_ns: int) -> ImpedanceGains:
        """The gains of the tick at ``t_ns`` (the target object itself once reached)."""
        self._ticked = True
        if self._start is None:
            return self.current
        if self._start_ns is None:  # the first tick that sees the target starts the ramp
            self._start_ns = int(t_ns)
        tau = (int(t_ns) - self._start_ns) / self._duration_ns
        if tau >= 1.0:
            self.finish()
        else:
            self.current = interpolated(self._start, self.target, ramp_fraction(tau))
        return self.current

    def finish(self, restart: bool = False):
        """The target at once; ``restart``: a new tick sequence (no earlier command to bump
        from, nor until its first tick)."""
        self.current = self.target
        self._start = self._start_ns = None
        if restart:
            self._ticked = False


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
    """The payload on ``carrier`` (:class:`ddarm_idic.core.payload.PayloadCarrier`), ramped like
    the gains (:class:`GainRamp`): a new target is reached over ``ramp_time_ns`` of tick time
    along :func:`ramp_fraction`, blend(start, target, s), starting at the first tick that sees it
    from the payload on the model then (a change during a ramp restarts it from there); 0: at
    once.  A tick time before the ramp's start (a restarted driver) starts it again there."""

    def __init__(self, carrier, payload: Payload, ramp_time_ns: int = 0):
        self.carrier = carrier
        self.ramp_time_ns = int(ramp_time_ns)
        self.start = self.target = payload
        self._t0 = None
        carrier.set(payload)

    @property
    def ramping(self) -> bool:
        return self.start is not self.target

    def change(self, payload: Payload):
        """A new target, ramped to from the payload on the model now."""
        self.start, self.target, self._t0 = self.carrier.payload, payload, None
        if self.ramp_time_ns <= 0:
            self.finish()

    def finish(self):
        """The target at once (a new tick sequence: nothing to bump from)."""
        self.start = self.target
        self.carrier.set(self.target)

    def at(self, t_ns: int) -> Payload:
        """The payload at tick time ``t_ns`` (the first call after a change starts the ramp)."""
        if self.start is self.target:
            return self.target
        if self._t0 is None:
            self._t0 = int(t_ns)
        elif t_ns < self._t0:  # time went back: blend on from where it is
            self.start, self._t0 = self.carrier.payload, int(t_ns)
        tau = (int(t_ns) - self._t0) / self.ramp_time_ns
        if tau >= 1.0:
            self.start = self.target
            return self.target
        return blend(self.start, self.target, ramp_fraction(tau))

    def apply(self, t_ns: int):
        """Put the payload of ``t_ns`` on the model (only when it changed)."""
        payload = self.at(t_ns)
        if payload != self.carrier.payload:
            self.carrier.set(payload)
