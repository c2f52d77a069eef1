"""The latched stops of the safety envelope: over a limit, the safe command until ~/resume.

Decides, tick by tick, whether the controller is stopped (docs/safety.md "Envelope: latched
stops"): a measured contact force |f| above ``max_contact_force`` for ``contact_force_periods``
consecutive ticks, a measured end-effector speed |J_v(q) q'| above ``max_measured_speed``, or a
``~/stop`` request stop it at that tick; it stays stopped (the safe command at every tick) until
``~/resume``, after which the next tick controls from where the arm is (``runtime/scheduler.py``
does both).  A tick that raises stops it as well (``tick_error``, :meth:`SafetyLatch.fail`;
docs/safety.md "A tick that fails").  A limit of 0 is off.
ROS-free: numpy arrays in model order and integer ns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

#: Why the controller stopped: ~/stop, the limit that was passed, or a tick that raised.
STOP_REASONS = ("stop", "max_contact_force", "max_measured_speed", "tick_error", "callback_error")
#: The longest exception text a tick_error keeps (its first line; the log has the traceback).
MAX_ERROR_TEXT = 300
#: Upper ends of the limits' ranges (N, m/s): parameter ranges, not physical limits.
MAX_CONTACT_FORCE = 1e6
MAX_MEASURED_SPEED = 100.0
MAX_CONTACT_FORCE_PERIODS = 100_000
#: The defaults: the paper scenario (its impact peaks at 135.13 N, 113.2 N at a tick, 0.53 m/s)
#: and the Panda's (172 N, 0.33 m/s) run unchanged.
DEFAULT_MAX_CONTACT_FORCE = 300.0
DEFAULT_CONTACT_FORCE_PERIODS = 5
DEFAULT_MAX_MEASURED_SPEED = 2.0
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def describe_error(exc: BaseException) -> str:
    """``Type: first line of the message`` (at most MAX_ERROR_TEXT characters of it)."""
    lines = str(exc).strip().splitlines()
    text = lines[0] if lines else ""
    if len(text) > MAX_ERROR_TEXT:
        text = text[:MAX_ERROR_TEXT] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


@dataclass(frozen=True)
class Trip:
    """A stop: why (one of STOP_REASONS), at which tick, and what was measured."""

    reason: str
    tick_ns: int
    detail: str


class SafetyLatch:
    """The latch of one configured controller (see the module docstring)."""

    def __init__(self, arm, max_contact_force=DEFAULT_MAX_CONTACT_FORCE,
                 contact_force_periods=DEFAULT_CONTACT_FORCE_PERIODS,
                 max_measured_speed=DEFAULT_MAX_MEASURED_SPEED):
        self.arm = arm
        self._data = arm.model.createData()
        # the force rows of f (task rows 0-2 of the twist; a pose task's moment rows are not)
        self._force_rows = np.flatnonzero(np.asarray(arm.task_axes) < 3)
        self.max_contact_force = float(max_contact_force)
        self.contact_force_periods = int(contact_force_periods)
        self.max_measured_speed = float(max_measured_speed)
        self.trip = None  # the Trip that stopped the controller; None: running
        self.over = 0  # consecutive ticks with |f| above max_contact_force
        self.last_tick_ns = None  # the newest tick checked
        self._stop_requested = False
        self._rejoin = False

    @property
    def stopped(self) -> bool:
        return self.trip is not None

    @property
    def setters(self) -> dict:
        """The parameter setters (a change, with limits_read_only false, at the next tick)."""
        return {
            "max_contact_force": lambda v: setattr(self, "max_contact_force", float(v)),
            "contact_force_periods": lambda v: setattr(self, "contact_force_periods", int(v)),
            "max_measured_speed": lambda v: setattr(self, "max_measured_speed", float(v)),
        }

    # ------------------------------------------------------------------ measurements

    def contact_force(self, f) -> float:
        """|f| of the force rows of f (task rows, base frame: what the controller uses)."""
        return float(np.linalg.norm(np.asarray(f, dtype=float)[self._force_rows]))

    def measured_speed(self, q, dq) -> float:
        """|v| of the end-effector origin in the base frame, v = J_v(q) q' (all 3 axes)."""
        model, data = self.arm.model, self._data
        pin.forwardKinematics(model, data, q, dq)
        return float(np.linalg.norm(
            pin.getFrameVelocity(model, data, self.arm.ee_frame_id, LWA).linear))

    # ------------------------------------------------------------------ the tick

    def check(self, f, q, dq, t_ns: int) -> Trip | None:
        """At the tick ``t_ns`` with force f and state (q, q'): the Trip that stops the
        controller at this tick, or None (running, or stopped before)."""
        self.last_tick_ns = int(t_ns)
        if self.trip is not None:
            return None
        trip = None
        if self._stop_requested:
            trip = Trip("stop", int(t_ns), "~/stop called")
        force = self.contact_force(f)
        limit = self.max_contact_force
        self.over = self.over + 1 if limit > 0.0 and force > limit else 0
        if trip is None and limit > 0.0 and self.over >= self.contact_force_periods:
            trip = Trip("max_contact_force", int(t_ns), (
                f"|f| = {force:.2f} N > max_contact_force {limit:g} N for {self.over} "
                f"consecutive tick(s) (contact_force_periods {self.contact_force_periods})"))
        if trip is None and self.max_measured_speed > 0.0:
            speed = self.measured_speed(q, dq)
            if not speed <= self.max_measured_speed:  # a non-finite speed too
                trip = Trip("max_measured_speed", int(t_ns), (
                    f"|J_v(q) q'| = {speed:.4g} m/s > max_measured_speed "
                    f"{self.max_measured_speed:g} m/s"))
        if trip is not None:
            self.trip, self._stop_requested = trip, False
        return trip

    def fail(self, t_ns: int, exc: BaseException, reason: str = "tick_error",
             where: str | None = None) -> Trip | None:
        """The tick ``t_ns`` raised ``exc`` (``reason`` ``callback_error``: a callback outside
        the ticks did, ``t_ns`` the last tick's): the Trip (the exception's type and message)
        that stops the controller at this tick, or None (stopped before)."""
        if reason not in ("tick_error", "callback_error"):
            raise ValueError(f"not a failure reason: {reason!r}")
        if reason == "tick_error":
            self.last_tick_ns = int(t_ns)
        if self.trip is not None:
            return None
        detail = describe_error(exc) if where is None else f"{where}: {describe_error(exc)}"
        self.trip, self._stop_requested = Trip(reason, int(t_ns), detail), False
        return self.trip

    def take_rejoin(self) -> bool:
        """True once after a resume: the tick joins from where the arm is."""
        rejoin, self._rejoin = self._rejoin, False
        return rejoin

    # ------------------------------------------------------------------ the services

    def request_stop(self) -> str:
        """~/stop: the safe command from the next tick on, latched."""
        if self.trip is not None:
            return f"already stopped ({self.describe()}); ~/resume resumes"
        self._stop_requested = True
        return (f"stopping: the safe command from the next tick{self._after()}, latched until "
                "~/resume")

    def _after(self) -> str:
        """Which tick was the last (the next is the one a request acts at)."""
        return ("" if self.last_tick_ns is None
                else f" (after the tick at {self.last_tick_ns * 1e-9:.9f} s)")

    def resume(self) -> tuple:
        """~/resume: (resumed, message); from the next tick the controller holds or joins from
        where the arm is.  Nothing to resume while running."""
        if self.trip is None and not self._stop_requested:
            return False, "running: nothing to resume"
        was = self.describe() if self.trip is not None else "a ~/stop not yet at a tick"
        self.trip, self._stop_requested, self.over = None, False, 0
        self._rejoin = True
        return True, (f"resuming from the next tick{self._after()}: the controller holds or "
                      f"joins from where the arm is (was: {was})")

    # ------------------------------------------------------------------ the status

    def describe(self) -> str:
        trip = self.trip
        if trip is None:
            return "running"
        return f"stopped by {trip.reason} at {trip.tick_ns * 1e-9:.6f} s: {trip.detail}"

    @property
    def level(self) -> str:
        """error after a limit or a tick_error, warn after ~/stop, ok running."""
        if self.trip is None:
            return "ok"
        return "warn" if self.trip.reason == "stop" else "error"

    @property
    def message(self) -> str:
        return f"{self.describe()}; the safe command until ~/resume"

    def values(self) -> list:
        """[(key, text)]: envelope running | stopped, stopped_by none | a STOP_REASON,
        stopped_at_ns the tick the stop began at ('' while running)."""
        trip = self.trip
        return [("envelope", "running" if trip is None else "stopped"),
                ("stopped_by", "none" if trip is None else trip.reason),
                ("stopped_at_ns", "" if trip is None else str(trip.tick_ns))]
