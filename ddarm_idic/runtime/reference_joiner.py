"""Reference joining: the target the impedance tracks never jumps.

Decides x_d, x_d', x_d'' (and whether the null-space task is on) at every tick.
The target is the active reference (a :class:`~ddarm_idic.core.reference.SampledReference`
and its start time) or, without one, a hold point.  Whenever the target changes
under the arm — the first tick of a new reference (one whose start is already past,
one that starts far from the arm, one that replaces a running reference) or the
first tick after a stale period or a restart — the target's sample at that tick is
compared with the arm's end-effector position and velocity:

* within ``position_tolerance`` (m) and ``velocity_tolerance`` (m/s): tracked as is;
* otherwise a **join** is planned: the quintic in time that starts at the arm's
  (x, x') with the previous target's acceleration and meets the target's (x_d,
  x_d', x_d'') at t0 + T (position, velocity and acceleration continuous at both
  ends, so the torque does not step), with the shortest T (geometric search) whose
  task speed stays within max(``max_speed``, the arm's and the target's own speed at
  the ends) and whose acceleration stays within max(``max_acceleration``, the ends'
  own); after t0 + T the target itself is tracked.

A switch from another source of the target (a streamed target, ``runtime/reference_source.py``)
hands the joiner that source's last reference state (x_d, x_d', x_d'') with the new reference
(:meth:`ReferenceJoiner.join_from`): the join then starts there instead of at the arm, and is
planned whatever the distance (the target stays continuous in position, velocity and
acceleration).

A hold point is the end-effector position of the first state (at rest, null motion
only damped).  Re-captured after a stale period or a restart, it is where the arm is
then; if the arm is moving, a join brings it to rest within the same limits (the hold
point is where that stop ends).

Every change is reported by :meth:`ReferenceJoiner.sample` as a :class:`JoinEvent`
(how late the reference was, how far the arm was, the join's duration and peaks) for
the node to log.  ROS-free: times in integer ns, numpy arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Join durations tried: JOIN_MIN_S * COARSE_RATIO**k up to JOIN_MAX_S, then FINE_STEPS in between.
JOIN_MIN_S = 0.02
JOIN_MAX_S = 30.0
COARSE_RATIO = 1.5
FINE_STEPS = 8
#: Points of u in [0, 1] where a candidate join's speed and acceleration are checked.
JOIN_SAMPLES = 65


class QuinticJoin:
    """x(t) for t0 <= t <= t0 + T: the quintic matching (x, x', x'') at both ends."""

    def __init__(self, t0_ns: int, duration_s: float, start, end):
        self.t0_ns = int(t0_ns)
        self.duration_s = float(duration_s)
        self.end_ns = self.t0_ns + int(round(duration_s * 1e9))
        self._c = quintic_coefficients(duration_s, start, end)  # (6, m), in u = (t - t0) / T

    def sample(self, t_ns: int):
        T = self.duration_s
        u = min(max((t_ns - self.t0_ns) * 1e-9 / T, 0.0), 1.0)
        c = self._c
        x = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))))
        dx = (c[1] + u * (2 * c[2] + u * (3 * c[3] + u * (4 * c[4] + u * 5 * c[5])))) / T
        ddx = (2 * c[2] + u * (6 * c[3] + u * (12 * c[4] + u * 20 * c[5]))) / (T * T)
        return x, dx, ddx


def quintic_coefficients(T, start, end):
    """c_0..c_5 (rows) of x(u) = sum c_j u^j, u in [0, 1], with x, x', x'' (in t) at both ends.

    ``start`` and ``end`` are (x, x', x'') triples of m-vectors; T may be an array (K,)
    with ``end`` components of shape (K, m): then the result is (K, 6, m).
    """
    T = np.asarray(T, dtype=float)
    p0, v0, a0 = (np.asarray(s, dtype=float) for s in start)
    p1, v1, a1 = (np.asarray(s, dtype=float) for s in end)
    if T.ndim:
        T = T[:, None]
    V0, V1 = T * v0, T * v1
    A0, A1 = T * T * a0, T * T * a1
    dp = p1 - p0
    c3 = 10.0 * dp - 6.0 * V0 - 4.0 * V1 - 1.5 * A0 + 0.5 * A1
    c4 = -15.0 * dp + 8.0 * V0 + 7.0 * V1 + 1.5 * A0 - A1
    c5 = 6.0 * dp - 3.0 * V0 - 3.0 * V1 - 0.5 * A0 + 0.5 * A1
    p0b = np.broadcast_to(p0, dp.shape)
    return np.stack((p0b, V0, 0.5 * A0, c3, c4, c5), axis=-2)


@dataclass
class JoinPlan:
    join: QuinticJoin
    peak_speed: float
    peak_acceleration: float
    within_limits: bool


def _candidates(durations, start, end_at, max_speed, max_acceleration):
    """Peak speed, peak acceleration and within-limits flag of the join of every duration."""
    ends = [end_at(float(T)) for T in durations]
    p1, v1, a1 = (np.array([e[k] for e in ends]) for k in range(3))  # (K, m) each
    c = quintic_coefficients(durations, start, (p1, v1, a1))  # (K, 6, m)
    T = durations[:, None, None]
    vel = np.einsum("js,kjm->ksm", _DVEL, c[:, 1:, :]) / T  # (K, S, m)
    acc = np.einsum("js,kjm->ksm", _DACC, c[:, 2:, :]) / (T * T)
    peak_v = np.linalg.norm(vel, axis=2).max(axis=1)
    peak_a = np.linalg.norm(acc, axis=2).max(axis=1)
    v0, a0 = np.linalg.norm(start[1]), np.linalg.norm(start[2])
    v_limit = np.maximum(max(max_speed, v0), np.linalg.norm(v1, axis=1)) * (1 + 1e-9)
    a_limit = np.maximum(max(max_acceleration, a0), np.linalg.norm(a1, axis=1)) * (1 + 1e-9)
    ok = (peak_v <= v_limit) & (peak_a <= a_limit)
    violation = np.maximum(peak_v / v_limit, peak_a / a_limit)
    return ends, peak_v, peak_a, ok, violation


_U = np.linspace(0.0, 1.0, JOIN_SAMPLES)
_DVEL = np.stack([np.ones_like(_U), 2 * _U, 3 * _U**2, 4 * _U**3, 5 * _U**4])  # (5, S)
_DACC = np.stack([2 * np.ones_like(_U), 6 * _U, 12 * _U**2, 20 * _U**3])  # (4, S)


def plan_join(t0_ns, start, end_at, max_speed, max_acceleration):
    """The shortest join from ``start`` (x, x', x'') at t0 to ``end_at(T)`` (x, x', x'' at
    t0 + T) within the limits (see the module docstring); the least-violating one if none is.

    Durations JOIN_MIN_S * COARSE_RATIO**k are tried first, then FINE_STEPS between the last
    one that fails and the first that meets the limits (about 30 joins evaluated in all)."""
    coarse = JOIN_MIN_S * COARSE_RATIO ** np.arange(
        int(math.ceil(math.log(JOIN_MAX_S / JOIN_MIN_S) / math.log(COARSE_RATIO))) + 1)
    ends, peak_v, peak_a, ok, violation = _candidates(coarse, start, end_at, max_speed,
                                                      max_acceleration)
    if ok.any():
        k = int(np.flatnonzero(ok)[0])
        if k > 0:
            fine = np.linspace(coarse[k - 1], coarse[k], FINE_STEPS + 2)[1:-1]
            f_ends, f_v, f_a, f_ok, _ = _candidates(fine, start, end_at, max_speed,
                                                    max_acceleration)
            if f_ok.any():
                j = int(np.flatnonzero(f_ok)[0])
                join = QuinticJoin(t0_ns, float(fine[j]), start, f_ends[j])
                return JoinPlan(join, float(f_v[j]), float(f_a[j]), True)
    else:
        k = int(np.argmin(violation))
    join = QuinticJoin(t0_ns, float(coarse[k]), start, ends[k])
    return JoinPlan(join, float(peak_v[k]), float(peak_a[k]), bool(ok[k]))


@dataclass
class JoinEvent:
    """What changed at a tick, for the log."""

    kind: str  # "reference" | "hold"
    tick_ns: int
    lateness_s: float | None  # reference: tick time - its start time (> 0: started before)
    distance_m: float  # |x_target - x| at the tick
    speed_difference: float  # |x_target' - x'| at the tick
    plan: JoinPlan | None  # None: tracked as is
    hold: np.ndarray | None = None  # the hold point (kind "hold")
    after_stale: bool = False
    from_state: bool = False  # joined from a given reference state (join_from), not the arm


class ReferenceJoiner:
    """The target at every tick; see the module docstring."""

    def __init__(self, m, max_speed=0.55, max_acceleration=3.0,
                 position_tolerance=0.001, velocity_tolerance=0.01):
        self.m = m
        self.max_speed = max_speed
        self.max_acceleration = max_acceleration
        self.position_tolerance = position_tolerance
        self.velocity_tolerance = velocity_tolerance
        self.reference = None
        self.start_ns = 0
        self.hold = None
        self.join = None
        self._check = True  # compare the target with the arm at the next tick
        self._after_stale = False
        self._from = None  # join_from: the (x, x', x'') the next check starts from
        self._last_ddx = np.zeros(m)
        self._zero = np.zeros(m)

    # -------------------------------------------------------------- inputs

    def set_reference(self, reference, start_ns: int):
        """A new valid reference: joined (if needed) from the next tick on."""
        self.reference, self.start_ns = reference, int(start_ns)
        self._check = True
        self._from = None

    def join_from(self, state):
        """The next check joins the reference (set first) from ``state`` = (x, x', x'') — the
        previous source's reference state at that tick — rather than from the arm, always
        with a join (continuous in position, velocity and acceleration)."""
        if self.reference is None:
            raise ValueError("join_from needs a reference (set_reference first)")
        self._from = tuple(np.array(s, dtype=float) for s in state)
        self._check = True

    @property
    def joins_from_state(self) -> bool:
        """True while a :meth:`join_from` waits for the next check."""
        return self._from is not None

    def resume(self, after_stale: bool = True):
        """Input was stale or the tick sequence restarted: re-check the target at the next tick
        (without a reference: re-capture the hold point where the arm is then)."""
        self._check = True
        self._after_stale = after_stale
        self._from = None  # the arm is what counts after a stale period or a restart
        self.join = None
        if self.reference is None:
            self.hold = None

    def forget_reference(self):
        """No reference any more (a deactivated controller): the next check captures a hold
        point where the arm is then, starting from rest (no previous target's acceleration)."""
        self.reference, self.hold, self.join = None, None, None
        self._check, self._after_stale = True, False
        self._last_ddx = np.zeros(self.m)

    @property
    def tracking_reference(self) -> bool:
        return self.reference is not None

    # -------------------------------------------------------------- the tick

    def _target(self, t_ns):
        if self.reference is None:
            return self.hold, self._zero, self._zero
        return self.reference.sample((t_ns - self.start_ns) * 1e-9)

    def sample(self, t_ns: int, arm_state):
        """(x_d, x_d', x_d'', secondary_task, event) at the tick time ``t_ns``.

        ``arm_state()`` gives the arm's task (x, x') at t_ns; it is called only when the
        target is checked.  ``event`` is a :class:`JoinEvent` when the target changed, else None.
        """
        event = None
        if self._check:
            event = self._check_target(t_ns, arm_state)
        secondary = self.reference is not None
        if self.join is not None:
            if t_ns < self.join.end_ns:
                x, dx, ddx = self.join.sample(t_ns)
                self._last_ddx = ddx
                return x, dx, ddx, secondary, event
            self.join = None
        x, dx, ddx = self._target(t_ns)
        self._last_ddx = ddx
        return x, dx, ddx, secondary, event

    def target_at(self, t_ns: int):
        """(x_d, x_d', x_d'') at ``t_ns`` as the last :meth:`sample` left it (no checks)."""
        if self.join is not None and t_ns < self.join.end_ns:
            return self.join.sample(t_ns)
        return self._target(t_ns)

    def _check_target(self, t_ns, arm_state):
        self._check = False
        after_stale, self._after_stale = self._after_stale, False
        limits = (self.max_speed, self.max_acceleration)
        if self._from is not None:  # a source switch: from the previous source's state, always
            start, self._from = self._from, None
            xt, vt, _ = self._target(t_ns)
            plan = plan_join(t_ns, start, lambda T: self._target(t_ns + int(round(T * 1e9))),
                             *limits)
            self.join = plan.join
            return JoinEvent("reference", t_ns, (t_ns - self.start_ns) * 1e-9,
                             float(np.linalg.norm(xt - start[0])),
                             float(np.linalg.norm(vt - start[1])), plan, self.hold,
                             from_state=True)
        x, v = arm_state()
        # the previous target's acceleration (the torque does not step), none after a stale period
        start = (x, v, self._zero if after_stale else self._last_ddx)
        if self.reference is None and self.hold is None:
            speed = float(np.linalg.norm(v))
            if not after_stale or speed <= self.velocity_tolerance:
                self.hold, self.join = np.array(x, dtype=float), None
                return JoinEvent("hold", t_ns, None, 0.0, speed, None, self.hold, after_stale)
            # moving after a stale period: stop within the limits; the hold is where it stops
            plan = plan_join(t_ns, (x, v, self._zero),
                             lambda T: (x + v * (0.5 * T), self._zero, self._zero), *limits)
            self.join = plan.join
            self.hold = plan.join.sample(plan.join.end_ns)[0]
            return JoinEvent("hold", t_ns, None, 0.0, speed, plan, self.hold, after_stale)
        xt, vt, _ = self._target(t_ns)
        distance = float(np.linalg.norm(xt - x))
        dspeed = float(np.linalg.norm(vt - v))
        lateness = (t_ns - self.start_ns) * 1e-9 if self.reference is not None else None
        kind = "reference" if self.reference is not None else "hold"
        if distance <= self.position_tolerance and dspeed <= self.velocity_tolerance:
            self.join = None
            return JoinEvent(kind, t_ns, lateness, distance, dspeed, None, self.hold, after_stale)
        plan = plan_join(t_ns, start, lambda T: self._target(t_ns + int(round(T * 1e9))), *limits)
        self.join = plan.join
        return JoinEvent(kind, t_ns, lateness, distance, dspeed, plan, self.hold, after_stale)


def describe(event: JoinEvent) -> str:
    """One log line for a JoinEvent."""
    if event.kind == "reference":
        late = event.lateness_s
        head = (f"reference first used {late:.3f} s after its start time" if late > 0
                else f"reference starts {-late:.3f} s after the tick that took it")
    else:
        head = ("after a stale period, " if event.after_stale else "") + (
            f"holding the end-effector at {np.round(event.hold, 6).tolist()} m")
    if event.plan is None:
        if event.kind == "hold" and event.lateness_s is None and event.distance_m == 0.0:
            return head
        return (f"{head}; the arm is {event.distance_m * 1e3:.3f} mm and "
                f"{event.speed_difference:.4f} m/s from it: tracked as is")
    plan = event.plan
    what = "the reference state" if event.from_state else "the arm"
    return (
        f"{head}; {what} is {event.distance_m * 1e3:.3f} mm and {event.speed_difference:.4f} m/s "
        f"from it: joined from {what} over {plan.join.duration_s:.3f} s (peak "
        f"{plan.peak_speed:.3f} m/s, {plan.peak_acceleration:.3f} m/s^2"
        + ("" if plan.within_limits else "; the limits cannot be met: the least-violating join")
        + ")"
    )
