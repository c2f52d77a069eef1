"""runtime.scheduler, lockstep: with a wrench publisher a tick state waits for the wrench with its
own stamp (no command meanwhile however much wall time passes, a warning only; its
re-publications are not ticks) and then uses that wrench's force; when the publisher goes away the
waiting tick is computed with f = 0."""

import numpy as np

from scheduler_port import PERIOD_NS, make


def test_a_tick_waits_for_the_wrench_with_its_stamp_and_uses_it():
    scheduler, port, logger, wall = make("lockstep")
    port.publishers = 1
    port.wrench(0, (1.0, 2.0, 0.0))
    scheduler.on_state(port.state(0))  # its wrench is there: computed at once
    assert [stamp for stamp, _ in port.commands] == [0]
    # base_link is the fixed root frame: f is the reading itself (on_environment, no bias)
    np.testing.assert_allclose(port.outputs[-1][1].out.f, [1.0, 2.0], rtol=0, atol=1e-12)

    tick = port.state(PERIOD_NS)
    scheduler.on_state(tick)  # no wrench stamped PERIOD_NS yet: the tick waits
    assert len(port.commands) == 1 and port.retrying
    wall.now += 30.0
    scheduler.on_wrench_retry()
    scheduler.on_state(tick)  # the simulator re-publishes the waiting tick: not a tick
    scheduler.on_wrench_retry()
    assert len(port.commands) == 1 and not port.resent
    assert "has waited 30.0 s (wall) for its WrenchStamped; still waiting" in logger.text()

    port.wrench(PERIOD_NS, (3.0, -1.0, 0.0))
    scheduler.on_wrench_retry()
    assert [stamp for stamp, _ in port.commands] == [0, PERIOD_NS] and not port.retrying
    np.testing.assert_allclose(port.outputs[-1][1].out.f, [3.0, -1.0], rtol=0, atol=1e-12)
    assert scheduler.rt.stats.wrench_waits == 1


def test_the_waiting_tick_gets_f_zero_when_the_publisher_is_gone():
    scheduler, port, logger, _ = make("lockstep")
    port.publishers = 1
    port.wrench(0, (5.0, 5.0, 0.0))
    scheduler.on_state(port.state(0))
    scheduler.on_state(port.state(PERIOD_NS))
    assert len(port.commands) == 1
    port.publishers = 0
    scheduler.on_wrench_retry()
    assert [stamp for stamp, _ in port.commands] == [0, PERIOD_NS]
    np.testing.assert_array_equal(port.outputs[-1][1].out.f, [0.0, 0.0])
    assert "the wrench publisher is gone while the tick at 0.004000 s" in logger.text()
