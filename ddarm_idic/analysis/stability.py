"""Is a run stable? Oscillation, lift-offs, saturation and non-finite values of one run, and
its verdict: ``stable``, ``chatters`` or ``unstable`` (docs/tuning.md, "Verdicts").

The oscillation of a signal over a window is its amplitude about a smooth trend:
sqrt(2) x the RMS of what a least-squares quadratic in t leaves (a sinusoid of amplitude A on
any quadratic trend gives A; the path makes the trend, the control loop the oscillation).

* Force, over the contact (the first to the last sample with |f| > 1 N, at the integration
  rate): windows of 50 ms every 25 ms; relative oscillation = amplitude / mean |f| of the
  window (at least 1 N; a window where the contact is lost has a large one).  The impact is
  the first 0.1 s of contact; the force has settled at the end of the last window above 5 %.
* Torque, every joint at the control ticks: windows of 0.1 s over the run; relative
  oscillation = amplitude / the joint's torque limit.  The windows that overlap the impact
  are left out, and for the chatter level also those before the force settled (a bouncing
  impact that dies out moves the torques as much as the force).

Verdict, first match:

* ``unstable``: a non-finite value (state, torque or force); the position error above
  0.2 m; a torque oscillation of half a joint's limit or more (the actuator's range: the
  loop is bounded by the limits, not by itself); or the force oscillation grows: its
  amplitude in the last window at least twice that of the first window after the impact,
  and above the chatter level there.
* ``chatters``: the force still oscillates by more than 5 % of its mean in the last window
  of the contact (it did not decay: a steady oscillation, or the arm still bouncing on the
  surface), or a torque oscillation above 5 % of a joint's limit once the force has settled.
* ``stable``: neither.  Lift-offs (contacts lost and regained) and saturation (a joint at
  its torque limit) are measured (``lift_offs``, ``saturated_s``), saturation named in the
  reasons, but on their own they change no verdict: an impact may bounce and settle, and
  pressing hard saturates a joint steadily without any oscillation.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

VERDICTS = ("stable", "chatters", "unstable")


@dataclass(frozen=True)
class Limits:
    """The thresholds of the verdict (the module docstring)."""

    contact_threshold_N: float = 1.0  # |f| above this: in contact (compare's)
    impact_window_s: float = 0.1  # the first s of contact: the impact (compare's)
    force_window_s: float = 0.05
    force_window_step_s: float = 0.025
    force_floor_N: float = 1.0  # the mean force a relative oscillation is taken of, at least
    torque_window_s: float = 0.1
    chatter_force: float = 0.05  # force oscillation / mean force
    growth: float = 2.0  # last / first force oscillation after the impact
    chatter_torque: float = 0.05  # torque oscillation / limit
    unstable_torque: float = 0.5
    runaway_m: float = 0.2  # position error
    min_samples: int = 6  # a window with fewer samples is not judged


LIMITS = Limits()


def oscillation(t: np.ndarray, y: np.ndarray) -> float:
    """sqrt(2) x RMS of y about its least-squares quadratic in t (0 for fewer than 4 samples)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if len(t) < 4:
        return 0.0
    half = 0.5 * (t[-1] - t[0]) or 1.0
    s = (t - 0.5 * (t[-1] + t[0])) / half
    basis = np.column_stack((np.ones_like(s), s, s * s))
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    residual = y - basis @ coef
    return float(np.sqrt(2.0 * np.mean(residual * residual)))


def windows(t: np.ndarray, start: float, end: float, width: float, step: float) -> list:
    """(first, last + 1) index pairs of the complete windows [a, a + width) in [start, end]."""
    out = []
    a = start
    while a + width <= end + 1e-12:
        i, j = np.searchsorted(t, a), np.searchsorted(t, a + width)
        out.append((a, int(i), int(j)))
        a += step
    return out


def contact_starts(force_t: np.ndarray, force: np.ndarray, threshold: float) -> np.ndarray:
    """Times at which a contact begins (|f| rises above ``threshold``)."""
    touching = force > threshold
    rising = np.flatnonzero(touching[1:] & ~touching[:-1]) + 1
    if touching.size and touching[0]:
        rising = np.concatenate(([0], rising))
    return force_t[rising]


def assess(t, tau, torque_limits, force_t, force, error, finite: bool = True,
           limits: Limits = LIMITS) -> dict:
    """Stability metrics and the verdict of one run.

    ``t`` (K,) the control ticks, ``tau`` (K, n) the commanded torques there, ``torque_limits``
    (n,), ``force_t`` / ``force`` (M,) |f| at every integration step, ``error`` (K,) the
    position error |x_d - x|, ``finite``: whether every state was finite.  Returns a dict:
    the metrics of the module docstring, ``verdict`` and ``verdict_reasons``.
    """
    t, tau = np.asarray(t, dtype=float), np.atleast_2d(np.asarray(tau, dtype=float))
    force_t, force = np.asarray(force_t, dtype=float), np.asarray(force, dtype=float)
    error, torque_limits = np.asarray(error, dtype=float), np.asarray(torque_limits, dtype=float)
    row = {key: None for key in STABILITY_METRICS}
    finite = bool(finite) and all(np.isfinite(a).all() for a in (tau, force, error))
    row["non_finite"] = not finite
    if not finite:
        row["verdict"], row["verdict_reasons"] = "unstable", "non-finite values"
        return row
    unstable, chatters, notes = [], [], []
    lim = limits
    row["max_position_error_mm"] = float(error.max()) * 1e3 if error.size else None
    if error.size and error.max() > lim.runaway_m:
        unstable.append(f"position error {error.max():.3g} m > {lim.runaway_m:g} m")

    period = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    at_limit = np.abs(tau) >= torque_limits * (1.0 - 1e-9)
    row["saturated_s"] = float(np.count_nonzero(at_limit.any(axis=1)) * period)
    if row["saturated_s"] > 0.0:
        notes.append(f"saturated {row['saturated_s']:.3f} s")

    starts = contact_starts(force_t, force, lim.contact_threshold_N)
    first = float(starts[0]) if starts.size else None
    row["lift_offs"] = max(int(starts.size) - 1, 0)
    impact_end = first + lim.impact_window_s if first is not None else None
    settled_at = impact_end
    if first is not None:
        row["lift_offs_after_impact"] = int(np.count_nonzero(starts >= impact_end))
        _force_oscillation(row, force_t, force, first, impact_end, lim, unstable, chatters)
        if row["force_oscillation"] is not None and row["force_oscillation"] <= lim.chatter_force:
            settled_at = max(impact_end, first + row["force_settling_s"])

    worst = worst_settled = 0.0
    width = lim.torque_window_s
    for a, i, j in windows(t, t[0], t[-1] + period, width, width):
        if j - i < lim.min_samples:
            continue
        if first is not None and a < impact_end and a + width > first:
            continue  # the impact's torque transient is not an oscillation
        amplitude = max(float(oscillation(t[i:j], tau[i:j, joint]) / torque_limits[joint])
                        for joint in range(tau.shape[1]))
        worst = max(worst, amplitude)
        if first is None or not (a < settled_at and a + width > first):
            worst_settled = max(worst_settled, amplitude)
    row["torque_oscillation"] = worst
    row["torque_oscillation_settled"] = worst_settled
    if worst >= lim.unstable_torque:
        unstable.append(f"torque oscillation {worst:.0%} of a joint's limit")
    elif worst_settled > lim.chatter_torque:
        chatters.append(f"torque oscillation {worst_settled:.1%} of a joint's limit")

    verdict = "unstable" if unstable else "chatters" if chatters else "stable"
    row["verdict"] = verdict
    row["verdict_reasons"] = "; ".join((unstable or chatters) + notes)
    return row


def _force_oscillation(row, force_t, force, first, impact_end, lim, unstable, chatters):
    """The force metrics of :func:`assess` over the contact [first, last sample in contact]."""
    last = float(force_t[np.flatnonzero(force > lim.contact_threshold_N)[-1]])
    relative, absolute, settled, span = [], [], [], None
    for a, i, j in windows(force_t, first, last, lim.force_window_s, lim.force_window_step_s):
        if j - i < lim.min_samples:
            continue
        span = (i, j)
        amplitude = oscillation(force_t[i:j], force[i:j])
        absolute.append(amplitude)
        relative.append(amplitude / max(float(force[i:j].mean()), lim.force_floor_N))
        settled.append(a >= impact_end - 1e-12)
    if not relative:
        return  # a contact shorter than one window
    above = [k for k, value in enumerate(relative) if value > lim.chatter_force]
    # windows start every step from the first contact: the last one above ends step k + width in
    row["force_settling_s"] = (lim.force_window_step_s * above[-1] + lim.force_window_s
                               if above else 0.0)
    row["force_oscillation"] = relative[-1]
    if any(settled):
        k0 = settled.index(True)
        row["force_oscillation_peak"] = max(relative[k0:])
        row["force_oscillation_growth"] = absolute[-1] / absolute[k0] if absolute[k0] > 0 else None
        growth = row["force_oscillation_growth"]
        if growth is not None and growth >= lim.growth and relative[-1] > lim.chatter_force:
            unstable.append(f"force oscillation growing x{growth:.1f}")
    if relative[-1] > lim.chatter_force:
        i, j = span
        lost = " (contact lost in it)" if (force[i:j] <= lim.contact_threshold_N).any() else ""
        chatters.append(f"force oscillation {relative[-1]:.0%} of the mean at the end of "
                        f"contact{lost}")


#: the columns :func:`assess` gives, with what they are
STABILITY_METRICS = {
    "non_finite": "a non-finite state, torque or force",
    "max_position_error_mm": "largest |x_d - x| of the run (mm)",
    "saturated_s": "time with a joint at its torque limit (s)",
    "lift_offs": "contacts lost and regained after the first contact",
    "lift_offs_after_impact": "... of them after the impact window",
    "force_oscillation": "force oscillation / mean force, last 50 ms window of the contact",
    "force_oscillation_peak": "the largest of them after the impact",
    "force_oscillation_growth": "force oscillation amplitude, last window / first after impact",
    "force_settling_s": "s from the first contact to the end of the last window above 5 %",
    "torque_oscillation": "largest torque oscillation / the joint's limit (impact left out)",
    "torque_oscillation_settled": "... outside the impact and the force's settling",
    "verdict": " | ".join(VERDICTS),
    "verdict_reasons": "what decided the verdict; saturation noted",
}


def limits_document(limits: Limits = LIMITS) -> dict:
    """The thresholds as plain data (sweep.json)."""
    return asdict(limits)
