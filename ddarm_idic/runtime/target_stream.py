"""A streamed target (a pose, or a twist) turned into a jerk-limited reference, tick by tick.

The maths (shares of the norm limits, the rotation vector about the current reference) is in
docs/equations.md, "Streamed targets".  ROS-free; times are integer ns of the caller's clock
(sim time in lockstep): nothing here reads a clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from ruckig import (
    ControlInterface,
    InputParameter,
    Ruckig,
    RuckigError,
    Synchronization,
    Trajectory,
)

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.pose_path import (
    LIMIT_RANGES,
    check_limit_pair,
    finite_vector,
    quaternion_rotation,
)
from ddarm_idic.core.task import task_rows

from .pose_reference import angular_rates

#: s without a twist message after which the reference is brought to rest (default).
TWIST_TIMEOUT_S = 0.1
#: | |q| - 1 | allowed for a streamed quaternion (it is then normalised).
UNIT_TOLERANCE = 1e-3
#: Per-axis limits are the shares times this: a state exactly at a limit stays inside it.
LIMIT_MARGIN = 1.0 + 1e-9
#: The least share of a rotation axis (then |u| = 1 again): an axis moved by the others is
#: not stuck.
MIN_SHARE = 0.01
#: An axis is over its share when beyond its limit times this (a plan ends within 1e-9 of it).
OVER = 1.0 + 1e-6
#: Below this times its scale (1 m or rad, the velocity limit, the acceleration limit) a
#: direction does not share the limits out.
NEGLIGIBLE = 1e-12
#: While axes are brought back into their shares, what the others keep of theirs (ruckig
#: needs a limit above 0 on an axis that has to move).
FLOOR = 1e-3


@dataclass(frozen=True)
class StreamLimits:
    """Norm limits of the streamed reference: (translation, rotation) each, m/s and rad/s, ..."""

    velocity: tuple = (0.25, 1.0)
    acceleration: tuple = (1.0, 4.0)
    jerk: tuple = (10.0, 40.0)


def check_limits(limits: StreamLimits) -> str | None:
    """None if every limit is two finite numbers within :data:`LIMIT_RANGES`, else the reason."""
    for name in LIMIT_RANGES:
        why = check_limit_pair(name, getattr(limits, name, None))
        if why:
            return why
    return None


def _time(t_ns):
    """(int ns, None) or (None, reason).  An integer is taken exactly (a wall-clock stamp,
    ~1.8e18 ns, is not a float: float(t) == t fails for most of them)."""
    if isinstance(t_ns, (int, np.integer)) and not isinstance(t_ns, bool):
        return int(t_ns), None
    try:
        if isinstance(t_ns, bool) or not float(t_ns) == int(t_ns):
            raise ValueError
        return int(t_ns), None
    except (TypeError, ValueError, OverflowError):
        return None, f"time must be an integer number of ns, got {t_ns!r}"


def limit_shares(directions, size, least=0.0) -> np.ndarray:
    """u with |u| = 1: u_i^2 = the mean of the squared unit vectors of ``directions`` (those
    not zero; all axes alike if none), each u_i at least ``least`` (then scaled back to
    |u| = 1).  Per-axis limits L u_i bound the norm by L."""
    m = np.zeros(size)
    count = 0
    for vec in directions:
        norm2 = float(vec @ vec)
        if norm2 > 0.0:
            m += vec * vec / norm2
            count += 1
    u = np.sqrt(m / count) if count else np.full(size, math.sqrt(1.0 / size))
    u = np.maximum(u, least)
    return u / np.linalg.norm(u)


def group_limits(u, jerk_before, v, a, limits_vaj, bound_velocity=True):
    """Per-axis (velocity, acceleration, jerk) limits of one group, and whether some axis is
    over its share (docs/equations.md, "Streamed targets").

    ``u``: the shares (|u| = 1); ``jerk_before``: the per-axis jerk limits of the plan that
    brought the state (v, a) here (None: J u).  Normally L u, A u, J u.  An axis is over in
    acceleration when |a_i| exceeds its limit (ruckig brings it down: it reaches no more than
    |a_i|), over in velocity (``bound_velocity``) when the velocity it reaches while its
    acceleration is brought to 0, peak_i = |v_i| + a_i^2 / (2 j_i) if a_i v_i > 0, exceeds its
    limit; such an axis keeps the jerk it had, so its peak is no more than the plan before let
    it reach.  The other axes share what the norms leave: X^2 - the sum of the over axes'
    |a_i|^2, peak_i^2, jerk_i^2."""
    L, A, J = limits_vaj
    n = len(u)
    lim_v, lim_a, lim_j = L * u, A * u, J * u
    with np.errstate(divide="ignore", invalid="ignore"):
        peak = np.abs(v) + np.where(v * a > 0.0, a * a / (2.0 * lim_j), 0.0)
    over_a = np.abs(a) > lim_a * OVER
    over_v = (peak > lim_v * OVER) if bound_velocity else np.zeros(n, dtype=bool)
    if not (over_a.any() or over_v.any()):  # the usual case: within the shares
        return lim_v * LIMIT_MARGIN, lim_a * LIMIT_MARGIN, lim_j * LIMIT_MARGIN, False
    before = J * u if jerk_before is None else np.minimum(np.asarray(jerk_before, float), J)
    for _ in range(2 * n + 1):
        lim_v, lim_a, lim_j = L * u, A * u, J * u
        lim_j[over_v] = before[over_v]
        _share_rest(lim_j, over_v, J**2 - float(lim_j[over_v] @ lim_j[over_v]))
        with np.errstate(divide="ignore", invalid="ignore"):
            peak = np.abs(v) + np.where(v * a > 0.0, a * a / (2.0 * lim_j), 0.0)
        _share_rest(lim_v, over_v, L**2 - float(peak[over_v] @ peak[over_v]))
        _share_rest(lim_a, over_a, A**2 - float(a[over_a] @ a[over_a]))
        # an over axis never gets more than it has (it may have become over by the others)
        lim_v[over_v] = np.minimum(lim_v[over_v], peak[over_v])
        lim_a[over_a] = np.minimum(lim_a[over_a], np.abs(a[over_a]))
        now_a = over_a | (np.abs(a) > lim_a * OVER)
        now_v = over_v | (peak > lim_v * OVER) if bound_velocity else over_v
        if np.array_equal(now_a, over_a) and np.array_equal(now_v, over_v):
            break
        over_a, over_v = now_a, now_v
    over = bool(np.any(over_a | over_v))
    return lim_v * LIMIT_MARGIN, lim_a * LIMIT_MARGIN, lim_j * LIMIT_MARGIN, over


def _share_rest(limits, over, left):
    """Scale the limits of the axes not ``over`` down to a norm of sqrt(left) (not below FLOOR
    of them: ruckig needs a limit above 0 on an axis that has to move)."""
    rest = float(limits[~over] @ limits[~over])
    if rest > 0.0:
        limits[~over] *= min(max(math.sqrt(max(left, 0.0) / rest), FLOOR), 1.0)


def taken_back(state, dt: float):
    """A stream state (t, p, v, a, R, omega, omega') moved by ``dt`` s (< 0: back) at constant
    acceleration: p + v dt + a dt^2 / 2, v + a dt, and R turned by exp(omega dt + omega' dt^2 / 2)
    (base frame, as the plans turn it), omega + omega' dt."""
    t, p, v, a, R, w, dw = state
    turn = np.asarray(pin.exp3(w * dt + 0.5 * dw * dt * dt), dtype=float)
    return (t + round(dt * 1e9), p + v * dt + 0.5 * a * dt * dt, v + a * dt, a.copy(), turn @ R,
            w + dw * dt, dw.copy())


class TargetStream:
    """The reference of a task driven by streamed targets (module docstring).

    ``task_axes``: the task rows (names or indices, as :func:`ddarm_idic.core.task.task_rows`;
    e.g. an arm's ``task_axes``): the stream plans the position rows, and the whole orientation
    when the task has orientation rows, nothing else.  Feed it:

    * :meth:`reset` (the reference state to take over from) before the first :meth:`sample`;
    * :meth:`set_pose` / :meth:`set_twist` whenever a target arrives (the newest one drives);
    * :meth:`sample` once per control tick: the :class:`TaskReference` of that tick.

    Every input method returns None when taken, else the reason it was rejected (the previous
    target stays).  Nothing raises at tick time.
    """

    def __init__(self, task_axes, limits: StreamLimits = StreamLimits(),
                 twist_timeout: float = TWIST_TIMEOUT_S):
        rows = task_rows(task_axes)
        why = check_limits(limits)
        if why:
            raise ValueError(why)
        if not (math.isfinite(twist_timeout) and twist_timeout > 0.0):
            raise ValueError(f"twist_timeout must be positive and finite, got {twist_timeout!r}")
        self.rows = rows
        self.position_axes = rows[rows < 3]
        self.orientation = bool(np.any(rows >= 3))
        self._omega_rows = rows[rows >= 3] - 3
        self.mp = len(self.position_axes)
        self.n = self.mp + (3 if self.orientation else 0)
        self.limits = limits
        self.twist_timeout = float(twist_timeout)
        self.last_error = None  # why ruckig refused the last plan it refused (the old one kept)
        self.fallbacks = 0  # plans made with evenly spread limits (the shares were refused)
        self._error = None
        self._ruckig = Ruckig(self.n)
        self._input = InputParameter(self.n)
        self._trajectories = [Trajectory(self.n), Trajectory(self.n)]
        self._goal = None  # ("pose", p, R) | ("twist", v, w, t_ns) | ("stop",)
        self._dirty = False
        self._state = None  # (t_ns, p, v, a, R, w, dw)
        self._plan = None  # (t0_ns, trajectory, p_0, anchor R_a, velocity interface?, goal)
        self._shares = None  # (u of each group, straight) of the last input, kept while re-sharing
        self._reshare = False  # an axis was over its share: plan again at the next tick
        self._jerk = None  # the per-axis jerk limits of the plan in force

    # ------------------------------------------------------------------ inputs

    def reset(self, t_ns: int, reference: TaskReference) -> str | None:
        """Take over from ``reference`` (the reference in force at ``t_ns``): the next samples
        start from its position, velocity and acceleration.  Without a target the stream then
        brings it to rest.  For a task with orientation rows ``reference.rotation`` is needed;
        angular rates of rows the task does not have are taken as 0."""
        mp = self.mp
        m = len(self.rows)
        p, why_p = finite_vector(reference.x, mp, "reference position")
        dx, why_v = finite_vector(reference.dx, m, "reference velocity")
        ddx, why_a = finite_vector(reference.ddx, m, "reference acceleration")
        t, why_t = _time(t_ns)
        if why_p or why_v or why_a or why_t:
            return why_p or why_v or why_a or why_t
        R = np.eye(3)
        w, dw = np.zeros(3), np.zeros(3)
        if self.orientation:
            if reference.rotation is None:
                return "reference rotation is missing (the task has orientation rows)"
            R = np.asarray(reference.rotation, dtype=float)
            if R.shape != (3, 3) or not np.all(np.isfinite(R)) or \
                    np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or abs(np.linalg.det(R) - 1.0) > 1e-6:
                return "reference rotation is not a finite rotation matrix"
            w[self._omega_rows] = dx[mp:]
            dw[self._omega_rows] = ddx[mp:]
        self._state = (t, p, dx[:mp].copy(), ddx[:mp].copy(), R, w, dw)
        self._plan = None
        self._jerk = None
        if self._goal is None:
            self._goal = ("stop",)
        self._dirty = True
        return None

    def set_pose(self, t_ns: int, position, quaternion) -> str | None:
        """A target pose (base frame; quaternion x, y, z, w).  Only what the task reads is
        checked and used: the position rows, and the orientation for orientation rows."""
        p, why = finite_vector(position, 3, "target position")
        q, why_q = finite_vector(quaternion, 4, "target quaternion (x, y, z, w)")
        if why or why_q:
            return why or why_q
        R = None
        if self.orientation:  # a planar or position task never reads the quaternion's norm
            R, why = quaternion_rotation(q, UNIT_TOLERANCE)
            if why:
                return "target " + why
        self._goal = ("pose", p[self.position_axes].copy(), R)
        self._dirty = True
        return None

    def set_twist(self, t_ns: int, linear, angular) -> str | None:
        """A target twist (base frame: the end-effector origin's velocity, the angular velocity)
        received at ``t_ns``; followed until no twist came for ``twist_timeout``."""
        v, why = finite_vector(linear, 3, "twist linear")
        w, why_w = finite_vector(angular, 3, "twist angular")
        t, why_t = _time(t_ns)
        if why or why_w or why_t:
            return why or why_w or why_t
        if not self.orientation:
            w = np.zeros(3)
        self._goal = ("twist", v[self.position_axes].copy(), w, t)
        self._dirty = True
        return None

    def set_limits(self, limits: StreamLimits) -> str | None:
        """New limits, used from the next tick's plan (from the current state: no jump)."""
        why = check_limits(limits)
        if why:
            return why
        self.limits = limits
        self._dirty = True
        return None

    def set_twist_timeout(self, seconds: float) -> str | None:
        try:
            seconds = float(seconds)
        except (TypeError, ValueError):
            return f"twist_timeout must be a number, got {seconds!r}"
        if not (math.isfinite(seconds) and seconds > 0.0):
            return f"twist_timeout must be positive and finite, got {seconds!r}"
        self.twist_timeout = seconds
        return None

    # ------------------------------------------------------------------ status

    @property
    def started(self) -> bool:
        return self._state is not None

    @property
    def mode(self) -> str:
        """``idle`` (no reset yet), ``held`` (at rest, nothing planned), ``pose``, ``twist``,
        ``stopping`` (a twist timed out, or nothing to follow: coming to rest)."""
        if self._state is None:
            return "idle"
        if self._plan is None and not (self._dirty or self._reshare):
            return "held"
        goal = self._goal[0]
        return {"pose": "pose", "twist": "twist", "stop": "stopping"}[goal]

    # ------------------------------------------------------------------ the tick

    def sample(self, t_ns: int) -> TaskReference | None:
        """The reference at the tick time ``t_ns`` (None before :meth:`reset`).  A new input
        since the last tick (target, limits, a twist timed out) is planned from it."""
        if self._state is None:
            return None
        t_ns = int(t_ns)
        if self._plan is not None:
            state, finished = self._evaluate(t_ns)
            self._state = state
            if finished:
                self._plan = None
        elif t_ns > self._state[0]:
            self._state = (t_ns,) + self._state[1:]  # held
        goal = self._goal
        if goal[0] == "twist" and t_ns - goal[3] > round(self.twist_timeout * 1e9):
            self._goal = ("stop",)
            self._dirty = True
        # a twist's rotation is planned again every tick, from phi = 0: the rotation vector
        # stays within a tick's turn, so J_l(phi) stays near I (a turning twist's omega would
        # otherwise drift off the commanded one as phi grows across it)
        turning = (self.orientation and self._plan is not None and self._plan[4]
                   and (self._state[5].any() or self._state[6].any()))
        if self._dirty or self._reshare or turning:
            fresh, self._dirty = self._dirty or self._reshare, False
            self._replan(fresh)
        return self._reference()

    def reference_at(self, t_ns: int) -> TaskReference | None:
        """The reference at ``t_ns`` on the plan in force, nothing planned or changed (e.g. the
        published error of a tick whose reference was sampled ahead); None before :meth:`reset`.

        Before the plan's start t_0 (a tick sampled at t + h that planned at t + h, asked for its
        error at t) it is the plan's start state taken back to ``t_ns`` (:func:`taken_back`): the
        plan starts from the state the reference had at t_0 (x_d, x_d', x_d'' continuous), so
        within the jerk limit j that is the reference there to |j| dt^3 / 6 (10 m/s^3 over a
        1.2 ms horizon: 3e-9 m). The plan's start itself there was off by x_d' h: 0.19 mm at
        0.16 m/s, in every replanning tick's published error (bench_soak's tracking error)."""
        if self._state is None:
            return None
        if self._plan is None:
            return self._reference()
        t_ns = int(t_ns)
        t0 = self._plan[0]
        if t_ns < t0:
            return self._reference(taken_back(self._evaluate(t0)[0], (t_ns - t0) * 1e-9))
        return self._reference(self._evaluate(t_ns)[0])

    # ------------------------------------------------------------------ internals

    def _reference(self, state=None) -> TaskReference:
        _, p, v, a, R, w, dw = self._state if state is None else state
        rows = self._omega_rows
        return TaskReference(p.copy(), np.concatenate((v, w[rows])), np.concatenate((a, dw[rows])),
                             R.copy() if self.orientation else None)

    def _evaluate(self, t_ns):
        """(state at t_ns, finished) on the current plan."""
        t0, trajectory, p0, anchor, velocity_interface, goal = self._plan
        tau = max(t_ns - t0, 0) * 1e-9
        mp = self.mp
        if tau >= trajectory.duration and (not velocity_interface or goal[0] == "stop"):
            zero_p, zero = np.zeros(mp), np.zeros(3)
            if not velocity_interface:  # reached: the target itself, at rest
                R = goal[2] if self.orientation else anchor
                p = goal[1]
            else:  # at rest where the stop ends
                y = np.array(trajectory.at_time(trajectory.duration)[0])
                R = np.asarray(pin.exp3(y[mp:]), dtype=float) @ anchor if self.orientation \
                    else anchor
                p = p0 + y[:mp]
            return (t_ns, p.copy(), zero_p, zero_p.copy(), R.copy(), zero, zero.copy()), True
        y, dy, ddy = (np.array(values) for values in trajectory.at_time(tau))
        if not self.orientation:
            return (t_ns, p0 + y, dy, ddy, anchor, np.zeros(3), np.zeros(3)), False
        phi = y[mp:]
        w, dw = angular_rates(phi, dy[mp:], ddy[mp:])
        R = np.asarray(pin.exp3(phi), dtype=float) @ anchor
        return (t_ns, p0 + y[:mp], dy[:mp], ddy[:mp], R, w, dw), False

    def _replan(self, fresh=True):
        """Plan from the current state (rotation vector phi = 0 about R_a = R, phi' = omega,
        phi'' = omega') to the goal, with the shares of a ``fresh`` input or the kept ones;
        keeps the previous plan when ruckig refuses."""
        t_ns, p, v, a, R, w, dw = self._state
        goal = self._goal
        mp = self.mp
        lim = self.limits
        velocity_interface = goal[0] != "pose"
        state_v = np.concatenate((v, w)) if self.orientation else v.copy()
        state_a = np.concatenate((a, dw)) if self.orientation else a.copy()
        if goal[0] == "pose":  # change: the way to the target
            change = goal[1] - p
            if self.orientation:
                change = np.concatenate((change, np.asarray(pin.log3(goal[2] @ R.T), dtype=float)))
        else:  # change: the velocity still to gain
            vt, wt = np.zeros(mp), np.zeros(3)
            if goal[0] == "twist":
                vt, wt = _clip(goal[1], lim.velocity[0]), _clip(goal[2], lim.velocity[1])
            change = (np.concatenate((vt, wt)) if self.orientation else vt) - state_v
        groups = [(slice(0, mp), 0)] + ([(slice(mp, self.n), 1)] if self.orientation else [])
        # rounding noise (1e-12 of 1 m or rad, of a velocity limit, of an acceleration limit)
        # set to 0: a noise component of the state would lie outside its (tiny) share of the limits
        for sl, g in groups:
            for x, scale in ((state_v, lim.velocity[g]), (state_a, lim.acceleration[g]),
                             (change, lim.velocity[g] if velocity_interface else 1.0)):
                part = x[sl]
                part[np.abs(part) <= NEGLIGIBLE * scale] = 0.0
        self._reshare = False
        if not np.any(change) and not np.any(state_a) and (not velocity_interface
                                                          or not np.any(state_v)):
            # at the target (or stopped), at rest: held, the target itself exactly
            if goal[0] == "pose":
                R = goal[2].copy() if self.orientation else R
                p = goal[1].copy()
            zero_p, zero = np.zeros(mp), np.zeros(3)
            self._state = (t_ns, p, zero_p, zero_p.copy(), R, zero, zero.copy())
            self._plan = None
            return
        if fresh or self._shares is None:
            shares, straight = [], True
            for sl, g in groups:
                if velocity_interface:  # the change of velocity, and the acceleration to end
                    directions = ((change[sl], lim.velocity[g]), (state_a[sl], lim.acceleration[g]))
                else:  # the way to the target, the change to full speed along it, the acceleration
                    way = change[sl]
                    norm = float(np.linalg.norm(way))
                    full = way * (lim.velocity[g] / norm) if norm > 0.0 else np.zeros_like(way)
                    directions = ((way, 1.0), (full - state_v[sl], lim.velocity[g]),
                                  (state_a[sl], lim.acceleration[g]))
                directions = [x for x, scale in directions
                              if np.linalg.norm(x) > NEGLIGIBLE * scale]
                straight = straight and _collinear(*directions)
                # every rotation axis a little: omega' = J_l(phi) phi'' + J_l' phi' reaches
                # axes that phi does not
                shares.append(limit_shares(directions, sl.stop - sl.start, MIN_SHARE * g))
            self._shares = (shares, straight)
        shares, straight = self._shares
        per_axis = [np.zeros(self.n) for _ in range(3)]
        for (sl, g), u in zip(groups, shares):
            before = None if self._jerk is None else self._jerk[sl]
            *limits, over = group_limits(u, before, state_v[sl], state_a[sl],
                                         (lim.velocity[g], lim.acceleration[g], lim.jerk[g]),
                                         bound_velocity=not velocity_interface)
            for k in range(3):
                per_axis[k][sl] = limits[k]
            self._reshare |= over
        # along a line: every axis the same profile scaled (Phase; Time across the two groups);
        # otherwise each axis on its own, so a small one never stretches the others
        # (a twist's translation in time, so its velocity goes nearly straight to the new one;
        # its rotation on its own: omega' = J_l phi'' + .. feeds small rates into other axes)
        if straight:
            self._input.per_dof_synchronization = None
            self._input.synchronization = Synchronization.Phase
        else:
            sync = [Synchronization.Time if velocity_interface else Synchronization.No] * mp
            self._input.per_dof_synchronization = sync + [Synchronization.No] * (self.n - mp)
        target = state_v + change if velocity_interface else change
        trajectory = self._calculate(state_v, state_a, target, velocity_interface, per_axis)
        if trajectory is None:  # refused: the same norms spread evenly over the axes
            self.fallbacks += 1
            even = [np.zeros(self.n) for _ in range(3)]
            for sl, g in groups:
                for k, name in enumerate(("velocity", "acceleration", "jerk")):
                    even[k][sl] = getattr(lim, name)[g] / math.sqrt(sl.stop - sl.start)
            trajectory = self._calculate(state_v, state_a, target, velocity_interface, even)
        if trajectory is None:
            self.last_error = self._error
            return  # keep the previous plan (or the held state); last_error says why
        self._plan = (t_ns, trajectory, p.copy(), R.copy(), velocity_interface, goal)
        self._jerk = np.array(self._input.max_jerk)
        if self.orientation:
            v, w, a, dw = state_v[:mp], state_v[mp:], state_a[:mp], state_a[mp:]
        else:
            v, a = state_v, state_a
        self._state = (t_ns, p, v, a, R, w, dw)

    def _calculate(self, v0, a0, target, velocity_interface, per_axis):
        inp = self._input
        zeros = [0.0] * self.n
        inp.control_interface = (ControlInterface.Velocity if velocity_interface
                                 else ControlInterface.Position)
        inp.current_position = zeros
        inp.current_velocity = v0.tolist()
        inp.current_acceleration = a0.tolist()
        if velocity_interface:
            inp.target_position = zeros
            inp.target_velocity = target.tolist()
        else:
            inp.target_position = target.tolist()
            inp.target_velocity = zeros
        inp.target_acceleration = zeros
        inp.max_velocity = per_axis[0].tolist()
        inp.max_acceleration = per_axis[1].tolist()
        inp.max_jerk = per_axis[2].tolist()
        in_use = None if self._plan is None else self._plan[1]
        spare = self._trajectories[1] if in_use is self._trajectories[0] else self._trajectories[0]
        try:
            result = self._ruckig.calculate(inp, spare)
        except (RuckigError, ValueError, RuntimeError) as exc:  # ValueError: an unnamed result code
            text = str(exc).strip()
            self._error = f"ruckig: {text.splitlines()[0] if text else repr(exc)}"
            return None
        if int(result) < 0 or not math.isfinite(spare.duration):
            self._error = f"ruckig: {result}"
            return None
        return spare


def _collinear(*vectors) -> bool:
    """True when all the vectors lie on one line through 0 (zero vectors lie on any)."""
    axis = next((x for x in vectors if np.any(x)), None)
    if axis is None:
        return True
    axis = axis / np.linalg.norm(axis)
    return all(np.linalg.norm(x - (x @ axis) * axis) <= 1e-12 * np.linalg.norm(x) for x in vectors)


def _clip(vector, limit):
    """``vector`` scaled down to norm ``limit`` if longer."""
    norm = float(np.linalg.norm(vector))
    return vector * (limit / norm) if norm > limit else vector.copy()
