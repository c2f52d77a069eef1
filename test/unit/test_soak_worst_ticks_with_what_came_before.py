"""soak_figures.worst_ticks: the largest errors of a minute, largest first, each with its own
tick's latency, the largest latency and the longest tick gap of the 20 ms before it (a known
answer, built by hand)."""

import numpy as np

from bench.soak_figures import worst_ticks

MS = 1_000_000


def test_the_worst_errors_and_what_preceded_them():
    ticks = np.arange(0, 100) * 4 * MS
    ticks = np.delete(ticks, [50, 51])  # a 12 ms gap: 200 and 204 ms missing
    latency = np.full(ticks.size, 1.0)
    latency[ticks == 196 * MS] = 7.5  # a late command 12 ms before the worst error
    error = np.full(ticks.size, 2e-5)
    error[ticks == 208 * MS] = 5e-5  # the worst: after the gap and the late one
    error[ticks == 40 * MS] = 3e-5
    worst = worst_ticks(ticks, error, ticks, latency, n=2)
    assert [w["stamp_ns"] for w in worst] == [208 * MS, 40 * MS]
    assert worst[0]["error_mm"] == 0.05 and worst[0]["latency_ms"] == 1.0
    assert worst[0]["latency_before_ms"] == 7.5 and worst[0]["gap_before_ms"] == 12.0
    assert worst[1]["latency_before_ms"] == 1.0 and worst[1]["gap_before_ms"] == 4.0
    lone = worst_ticks([8 * MS], [1e-5], [], [], n=1)[0]  # no command received: none known
    assert lone["latency_ms"] is None and lone["latency_before_ms"] is None
