"""runtime.scheduler, timer: each timer call takes the newest state in the reader and computes a
tick from it stamped with the node clock; a state re-sent with the stamp already taken does not
count as a new one; before any valid state nothing is commanded."""

import numpy as np

from scheduler_port import DQ0, Q0, make

MS = 1_000_000


def test_a_timer_tick_uses_the_newest_state_at_the_node_clock():
    scheduler, port, _, _ = make("timer")
    port.clock_ns = 5 * MS
    scheduler.on_timer()
    assert port.commands == []  # no state yet
    newest = Q0 + 0.02
    port.states = [port.state(MS, Q0, DQ0), port.state(2 * MS, newest, DQ0)]
    scheduler.on_timer()
    assert [stamp for stamp, _ in port.commands] == [5 * MS]
    np.testing.assert_array_equal(scheduler.rt.q, newest)
    assert scheduler.rt.stats.states == 1

    port.clock_ns = 9 * MS
    port.states = [port.state(2 * MS, Q0, DQ0)]  # the same stamp again
    scheduler.on_timer()
    assert [stamp for stamp, _ in port.commands] == [5 * MS, 9 * MS]
    assert scheduler.rt.stats.states == 1
    np.testing.assert_array_equal(scheduler.rt.q, newest)
