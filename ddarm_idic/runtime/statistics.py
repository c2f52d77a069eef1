"""Tick statistics: how many ticks, how long they took, how late their commands were.

Reports, for the controller's exit line (and the benchmarks that parse it):

* ``tick``: state callback (or timer) to command published, process time base
  (``time.perf_counter``): the controller's own cost per tick;
* ``latency``: the tick's state stamp to the command published, on the node clock
  (the figure latency compensation uses; meaningful when the driver stamps its
  states on the node's clock, e.g. the system clock of the same machine);
* counts: ticks, states received, ticks that waited for their wrench, joins, safe
  commands.

ROS-free.
"""

from __future__ import annotations

import collections

import numpy as np

#: Ticks kept for the statistics.
WINDOW = 100_000


def _figures(values, unit_scale):
    arr = np.asarray(values, dtype=float) * unit_scale
    return (f"{np.median(arr):.3f} ms median, {np.percentile(arr, 99):.3f} ms p99, "
            f"{arr.max():.3f} ms max")


class TickStatistics:
    def __init__(self):
        self.cost_s = collections.deque(maxlen=WINDOW)
        self.latency_ns = collections.deque(maxlen=WINDOW)
        self.ticks = 0
        self.states = 0
        self.wrench_waits = 0
        self.joins = 0
        self.safe_commands = 0

    def tick(self, cost_s: float, latency_ns):
        self.ticks += 1
        self.cost_s.append(cost_s)
        if latency_ns is not None:
            self.latency_ns.append(latency_ns)

    def summary(self) -> str:
        if not self.cost_s:
            return "no ticks computed"
        text = (
            f"{self.ticks} ticks from {self.states} JointState messages "
            f"({self.wrench_waits} waited for their wrench, {self.joins} joins, "
            f"{self.safe_commands} safe commands); last {len(self.cost_s)} ticks: state callback "
            f"to command published {_figures(self.cost_s, 1e3)}"
        )
        if self.latency_ns:
            text += f"; state stamp to command published {_figures(self.latency_ns, 1e-6)}"
        return text
