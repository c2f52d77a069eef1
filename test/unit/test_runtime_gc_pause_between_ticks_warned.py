"""runtime.controller_runtime.check_pauses (the watchdog's): a garbage collection longer than a
slow tick since the last check is a warning with its length and generation, also between ticks
(where no tick's 'took' line sees it); a shorter one is not; each is reported once."""

from scheduler_port import make
from ddarm_idic.runtime.gc_pauses import GcPauses


def test_a_long_collection_is_warned_once():
    scheduler, _, logger, _ = make("realtime")
    rt = scheduler.rt
    clock = iter([0.0, 0.0821, 1.0, 1.01])
    rt.gc = GcPauses(perf=lambda: next(clock))
    rt.gc._on_gc("start", {"generation": 2})
    rt.gc._on_gc("stop", {"generation": 2})  # 82.1 ms
    scheduler.on_watchdog()
    assert "a garbage collection (generation 2) paused the controller 82.1 ms" in logger.text()
    rt.log._last.clear()
    before = logger.text().count("garbage collection")
    rt.gc._on_gc("start", {"generation": 0})
    rt.gc._on_gc("stop", {"generation": 0})  # 10 ms: not slow
    scheduler.on_watchdog()
    assert logger.text().count("garbage collection") == before  # neither it nor the 82 ms again
    assert rt.gc.longest == 0.0821 and rt.gc.count == 2
    assert rt.gc.summary() == "garbage collection 2 passes, 92.1 ms in all, longest 82.1 ms"
