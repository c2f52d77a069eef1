"""The simulator's loops on the wall clock (docs/nodes.md#simulator): the lockstep wait for a
command at a tick (:class:`CommandWait`), and the pacing of the real-time modes (:class:`Pacer`:
when to sleep, when the loop fell behind, the real-time factor it achieved).

ROS-free: the caller passes ``time.monotonic()`` readings and step counts.
"""

from __future__ import annotations

#: s behind the wall clock after which the loop does not try to catch up in a burst
RESET_AFTER = 0.1


class Pacer:
    """Step k is due at ``ref_wall + (k - ref_step) * dt``; windows of ``report_period`` s
    give the achieved real-time factor."""

    def __init__(self, dt: float, step: int, now: float, report_period: float):
        self.dt = dt
        self.report_period = report_period
        self.ref_wall, self.ref_step = now, step
        self.window_wall, self.window_step = now, step
        self.behind = False

    def due(self, step: int) -> float:
        """The wall time step ``step`` is due at."""
        return self.ref_wall + (step - self.ref_step) * self.dt

    def fell_behind(self, now: float, step: int):
        """The loop is late at ``step``: remember it, and re-anchor when hopelessly late."""
        self.behind = True
        if now - self.due(step) > RESET_AFTER:
            self.ref_wall, self.ref_step = now, step

    def window(self, now: float, step: int):
        """None inside a window; at its end (real-time factor, window s, whether the loop fell
        behind in it), and a new window starts."""
        seconds = now - self.window_wall
        if seconds < self.report_period:
            return None
        rtf = (step - self.window_step) * self.dt / seconds
        behind = self.behind
        self.window_wall, self.window_step, self.behind = now, step, False
        return rtf, seconds, behind


class CommandWait:
    """The lockstep wait for a command after the tick state published at ``start``: the tick is
    re-published every ``republish_period`` s; from ``timeout`` s on the timeout applies (counted
    once per wait)."""

    def __init__(self, start: float, timeout: float, republish_period: float):
        self.start, self.timeout, self.period = start, timeout, republish_period
        self.republish_at = start + republish_period
        self.timed_out = False

    def republish_due(self, now: float) -> bool:
        """Whether to re-publish the tick now (then the next one is a period later)."""
        if now < self.republish_at:
            return False
        self.republish_at = now + self.period
        return True

    def expired(self, now: float) -> int:
        """0 before the timeout; from it on 1, and 2 the first time (count a timeout)."""
        if now - self.start < self.timeout:
            return 0
        first, self.timed_out = not self.timed_out, True
        return 2 if first else 1

    def sleep(self, now: float, serve_at: float) -> float:
        """s to wait for a command: until the next re-publication, the timeout or the next
        executor turn (``serve_at``), whichever comes first."""
        if now - self.start >= self.timeout:
            until = self.republish_at
        else:
            until = min(self.republish_at, self.start + self.timeout)
        return max(min(until, serve_at) - now, 0.0)
