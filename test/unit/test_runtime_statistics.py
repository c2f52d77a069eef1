"""runtime.statistics: the exit line reports the tick cost and the state-stamp-to-command latency
(median, p99, max) from what was recorded."""

from ddarm_idic.runtime.statistics import TickStatistics


def test_summary_reports_cost_and_latency():
    stats = TickStatistics()
    assert stats.summary() == "no ticks computed"
    for k in range(100):
        stats.tick(0.001 * (k + 1) / 100, 500_000 + 10_000 * k)
    stats.states, stats.joins = 400, 1
    text = stats.summary()
    assert text.startswith("100 ticks from 400 JointState messages")
    assert "1 joins" in text
    assert "state callback to command published 0.505 ms median" in text
    assert "state stamp to command published 0.995 ms median, 1.480 ms p99, 1.490 ms max" in text
    lockstep = TickStatistics()
    lockstep.tick(0.001, None)  # lockstep: no latency on sim time
    assert "state stamp" not in lockstep.summary()
