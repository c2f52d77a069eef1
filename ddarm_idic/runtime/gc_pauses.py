"""The garbage collector's pauses in this process, measured through ``gc.callbacks``.

A tick that is slow for no reason of its own is often a full collection that ran inside it: the
controller's slow-tick warning says how much of it was the collector's (docs/real_arm.md, "When a
tick is slow"). One instance per process (:data:`PROCESS`), installed once; the callbacks cost two
calls of a few hundred ns per collection.
"""

from __future__ import annotations

import gc
import time


class GcPauses:
    """Collections and their summed duration (s, ``perf`` clock) since :meth:`install`."""

    def __init__(self, perf=time.perf_counter):
        self._perf = perf
        self._start = None
        self.total = 0.0
        self.count = 0
        self.longest = 0.0  # the longest collection (s)
        self.recent = (0.0, None)  # the longest since take_recent(): (s, generation)

    def install(self):
        """Starts measuring (once: a second call changes nothing)."""
        if self._on_gc not in gc.callbacks:
            gc.callbacks.append(self._on_gc)
        return self

    def remove(self):
        if self._on_gc in gc.callbacks:
            gc.callbacks.remove(self._on_gc)

    def _on_gc(self, phase, info):
        if phase == "start":
            self._start = self._perf()
        elif self._start is not None:  # "stop"
            took = self._perf() - self._start
            self.total += took
            self.count += 1
            self._start = None
            if took > self.longest:
                self.longest = took
            if took > self.recent[0]:
                self.recent = (took, info.get("generation"))

    def take_recent(self):
        """(s, generation) of the longest collection since the last call, and forget it."""
        recent, self.recent = self.recent, (0.0, None)
        return recent

    def summary(self) -> str:
        return (f"garbage collection {self.count} passes, {self.total * 1e3:.1f} ms in all, "
                f"longest {self.longest * 1e3:.1f} ms")


#: this process's collector, measured from the first controller runtime on
PROCESS = GcPauses()
