"""Driver-rate check: whether the driver's measured state period lets the gains command it.

Decides, in ``mode: realtime``, whether ticks may command (docs/real_arm.md "Driver rate").  A
driver that applies the newest command at its next cycle makes every command act at least one
driver period after the state it answers; the paper's gains diverge with a whole 4 ms period
(a 250 Hz driver) and track a 500 Hz one (2 ms).  So:

* :data:`MEASURING` until :data:`MIN_WINDOWS` windows and :data:`MIN_STATES` states since the
  activation give an estimate of the period: no command (no hold either: the arm gets nothing);
* :data:`TOO_SLOW` while the period
  (:attr:`~ddarm_idic.runtime.state_intake.StatePeriod.driver_period_ns`: the total span over
  the states of the recent windows, one control period each; a window 1.5 x longer than the
  median next to a short one is a late stamp, the two taken together; the other long ones,
  where this controller missed states, left out) is above ``max_driver_period``: no command
  (the safe command once something was commanded).  Not the shortest window (a late stamp makes
  its window long and the next one short: a jittery 250 Hz driver's shortest window passed),
  not the mean over all windows (missed states lengthen it: 207 Hz for fake_arm_driver at
  250 Hz, the starting controller having missed some), not the median alone (jitter: 278 Hz);
  a 1 kHz driver reads as too slow only when in most control periods one of its four states
  reached the controller;
* :data:`OK` otherwise (after :data:`TOO_SLOW`: at most :data:`RESUME_FRACTION` of the limit, so a
  driver whose rate wanders about the limit does not toggle the arm between control and the
  safe command at every window, and that for :data:`RESUME_JUDGMENTS` judgments in a row: a
  driver that ran late and caught its cycles up back to back sent a burst of states stamped
  close together, which reads fast while it is among the recent windows; a 250 Hz
  fake_arm_driver stalled 0.33 s sent some 80 such, read as 387 Hz, and got commands);
  :data:`UNCHECKED` with ``max_driver_period`` 0.

:meth:`DriverRateCheck.judge` returns the verdict; :meth:`DriverRateCheck.reason` the text for
the status and the log: the measured period and rate, the delay a command waits, the limit.
ROS-free: integer ns in.
"""

from __future__ import annotations

import collections

import numpy as np

from .state_intake import StatePeriod

MEASURING = "measuring"
OK = "ok"
TOO_SLOW = "too_slow"
UNCHECKED = "unchecked"
VERDICTS = (MEASURING, OK, TOO_SLOW, UNCHECKED)
#: Windows (one control period of states each) measured after an activation before a verdict.
MIN_WINDOWS = 2
#: ... and distinct states (a stamp's jitter is then within 1/8 of the span).
MIN_STATES = 8
#: After TOO_SLOW, commanding again needs the period within this fraction of the limit ...
RESUME_FRACTION = 0.9
#: ... at this many judgments (ticks) in a row: four times the windows a burst stays among
#: (StatePeriod.WINDOWS, 8): 32, 128 ms at 250 Hz.
RESUME_JUDGMENTS = 4 * StatePeriod.WINDOWS
#: Recent arrival ages (state received minus its stamp) the reason reports the median of.
AGES = 16
#: An arrival age outside [0, this] (ns) is a clock offset, not a transport delay.
MAX_PLAUSIBLE_AGE_NS = 100_000_000


class DriverRateCheck:
    """The verdict on the driver's state period against ``max_period_s`` (0: not checked)."""

    def __init__(self, max_period_s: float):
        self.max_period_ns = 0
        self.set_limit(max_period_s)
        self.verdict = MEASURING
        self._ages = collections.deque(maxlen=AGES)
        self._within = 0  # judgments in a row within the resume limit while TOO_SLOW

    def set_limit(self, max_period_s: float):
        self.max_period_ns = int(round(float(max_period_s) * 1e9))

    def reset(self):
        """A new activation: measure afresh."""
        self.verdict = MEASURING
        self._ages.clear()
        self._within = 0

    def judge(self, period, age_ns=None) -> str:
        """The verdict after a window closed; ``period``: a StatePeriod, ``age_ns``: how long
        after its stamp the tick's state arrived (node clock; None: unknown)."""
        if age_ns is not None and 0 <= age_ns <= MAX_PLAUSIBLE_AGE_NS:
            self._ages.append(int(age_ns))
        if self.max_period_ns <= 0:
            self.verdict = UNCHECKED
        elif period.window_count < MIN_WINDOWS or period.states_counted < MIN_STATES:
            self.verdict = MEASURING
        else:
            limit = self.max_period_ns
            if self.verdict != TOO_SLOW:
                self.verdict = TOO_SLOW if period.driver_period_ns > limit else OK
            elif period.driver_period_ns > int(limit * RESUME_FRACTION):
                self._within = 0
            else:
                self._within += 1
                if self._within >= RESUME_JUDGMENTS:
                    self.verdict, self._within = OK, 0
        return self.verdict

    def reason(self, period) -> str:
        """The measured driver rate, the delay a command waits and the limit, in one line."""
        period_ns = period.driver_period_ns
        if period_ns is None:
            return "driver state period not measured yet"
        ms = period_ns * 1e-6
        ages = (f"; states arrive {np.median(self._ages) * 1e-6:.2f} ms after their stamp"
                if self._ages else "")
        text = (f"driver state period {ms:.2f} ms ({1e9 / period_ns:.0f} Hz, "
                f"{period.states_counted} states over the last {period.window_count} control "
                f"periods): a command waits for the driver's next cycle, it acts >= {ms:.2f} ms "
                f"after the state it answers{ages}")
        if self.max_period_ns > 0:
            relation = ">" if period_ns > self.max_period_ns else "<="
            text += f"; {relation} max_driver_period {self.max_period_ns * 1e-6:.2f} ms"
        return text
