"""runtime.gc_pauses: the collector's pauses are measured (gc.callbacks), and a slow tick's
warning says how much of the time since the tick before was the collector's."""

import gc
import itertools
import re
import time

from scheduler_port import PERIOD_NS, make
from ddarm_idic.runtime.gc_pauses import GcPauses


def test_a_collection_is_counted_with_its_duration():
    ticks = itertools.count()
    pauses = GcPauses(perf=lambda: next(ticks) * 0.03).install()  # each call 30 ms later
    try:
        before = pauses.count
        gc.collect()
        assert pauses.count >= before + 1  # a full collection: one start, one stop
        assert abs(pauses.total - 0.03 * (pauses.count - before)) < 1e-12
    finally:
        pauses.remove()
    assert pauses._on_gc not in gc.callbacks


def test_install_twice_measures_once():
    pauses = GcPauses().install().install()
    try:
        assert gc.callbacks.count(pauses._on_gc) == 1
    finally:
        pauses.remove()


def test_the_slow_tick_warning_names_the_collectors_share():
    scheduler, port, logger, _ = make("lockstep")
    rt = scheduler.rt
    clock = iter([0.0, 0.0425])  # one collection of 42.5 ms between the ticks
    rt.gc, rt._gc_mark = GcPauses(perf=lambda: next(clock)), 0.0
    scheduler.on_state(port.state(0))  # the first (may be slow: the kernels' first call)
    rt.log._last.clear()  # its slow-tick line (if any) does not throttle the next one
    rt.gc._on_gc("start", {})
    rt.gc._on_gc("stop", {})
    real = time.perf_counter
    rt._perf = lambda: real() + 0.08  # the next tick is 80 ms from its state callback
    scheduler.on_state(port.state(PERIOD_NS))
    line = re.search(r"tick at 0.004000 s took ([\d.]+) ms \(garbage collection since the tick "
                     r"before: ([\d.]+) ms\)", logger.text())
    assert line is not None, logger.text()
    assert float(line.group(1)) >= 80.0 and float(line.group(2)) == 42.5
