"""Pacing a stepping loop to the wall clock: when to sleep, when it fell behind, and the
real-time factor it achieved (the simulator's real-time modes, docs/nodes.md#simulator).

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
