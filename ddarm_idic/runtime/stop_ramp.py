"""The stop after a deactivate: the safe command for ``stop_ramp_time``, then no command.

Decides which ticks of a deactivated controller still get a command (docs/nodes.md
"Lifecycle").  Every tick whose time is less than ``stop_ramp_time`` after the stop's start
gets the safe command (the first one always, so a driver that keeps applying the last command
it got is left with the safe one); the first tick at or after that end gets none, and nothing
is commanded until the next activation.  The clock is the caller's, in integer ns:

* lockstep: the tick stamps (sim time), the stop starting at the first tick after the request,
  so the number of safe commands is ``ceil(stop_ramp_time / period)`` whatever the wall clock
  did meanwhile (a lockstep run stays a function of sim time);
* the real-time modes: the watchdog's clock (steady wall time, or the node clock on sim time),
  the stop starting at the request; the watchdog ends it when no tick came.

ROS-free.
"""

from __future__ import annotations

#: Largest stop_ramp_time (s): a parameter range, not a physical limit.
MAX_STOP_RAMP_TIME = 10.0


class StopRamp:
    """The safe-command window of one deactivation (see the module docstring)."""

    def __init__(self, duration_s: float, start_ns: int | None = None):
        self.duration_ns = int(round(float(duration_s) * 1e9))
        self.start_ns = None if start_ns is None else int(start_ns)
        self.commands = 0  # safe commands sent so far

    def covers(self, t_ns: int) -> bool:
        """Whether a tick at ``t_ns`` gets the safe command (the first tick starts a stop
        without a start time, and always gets it)."""
        if self.start_ns is None:
            self.start_ns = int(t_ns)
        return self.commands == 0 or t_ns - self.start_ns < self.duration_ns

    def over(self, t_ns: int) -> bool:
        """Whether the stop has ended by ``t_ns`` (False before its start is known)."""
        return self.start_ns is not None and t_ns - self.start_ns >= self.duration_ns

    def sent(self):
        """A safe command of the stop was published."""
        self.commands += 1

    @property
    def end_ns(self) -> int | None:
        return None if self.start_ns is None else self.start_ns + self.duration_ns
