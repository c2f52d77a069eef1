"""Stale-input watchdog: when the driver counts as gone, in missed driver periods.

Decides when the real-time modes (``realtime``, ``timer``) stop controlling and
command the safe command.  The input is stale when no valid state arrived for

    timeout = max(stale_periods * observed state period, stale_timeout_min)

(the period from the states' stamps, :class:`~ddarm_idic.runtime.state_intake.StatePeriod`;
before it is known, the floor alone).  A 1 kHz driver is stale after 10 missed
periods or the floor, whichever is longer; a 10 Hz one after 1 s.  The floor keeps a
25 kHz stream from going stale on a scheduling hiccup of this process.  A silence
longer than the timeout is confirmed at the next check (:meth:`check` returns
``SUSPECT`` first): if this process itself was not scheduled for a while, the states
queued meanwhile are taken by the executor before that next check.

Lockstep never uses it to act: in sim time a paused simulator is not a fault (its
time does not move either), and nothing measured on the wall clock may change a
lockstep run; the node only warns there.

ROS-free: the caller passes monotonic seconds.
"""

from __future__ import annotations

IDLE = "idle"  # no valid state yet: nothing to guard
FRESH = "fresh"
SUSPECT = "suspect"
STALE = "stale"  # just became stale
STILL_STALE = "still_stale"


def stale_timeout_s(period_ns, stale_periods: int, floor_s: float) -> float:
    """max(stale_periods * period, floor) in seconds (the floor alone while the period is
    unknown)."""
    if not period_ns:
        return float(floor_s)
    return max(stale_periods * period_ns * 1e-9, float(floor_s))


class StaleWatchdog:
    """Tracks the last valid state's arrival and says when the input went stale or came back."""

    def __init__(self, stale_periods: int = 10, floor_s: float = 0.05):
        self.stale_periods = int(stale_periods)
        self.floor_s = float(floor_s)
        self.last_alive = None
        self.stale = False
        self.stale_since = None
        self._suspect = False

    def timeout_s(self, period_ns) -> float:
        return stale_timeout_s(period_ns, self.stale_periods, self.floor_s)

    def alive(self, now_s: float) -> bool:
        """A valid state arrived at ``now_s``; True when this ends a stale period."""
        self.last_alive = now_s
        self._suspect = False
        if self.stale:
            self.stale = False
            return True
        return False

    def check(self, now_s: float, period_ns) -> str:
        if self.last_alive is None:
            return IDLE
        silent = now_s - self.last_alive
        if silent <= self.timeout_s(period_ns):
            self._suspect = False
            return FRESH
        if self.stale:
            return STILL_STALE
        if not self._suspect:
            self._suspect = True
            return SUSPECT
        self.stale = True
        self.stale_since = self.last_alive
        return STALE

    def silence_s(self, now_s: float) -> float:
        return 0.0 if self.last_alive is None else now_s - self.last_alive
