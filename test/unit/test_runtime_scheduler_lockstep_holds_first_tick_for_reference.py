"""runtime.scheduler, lockstep with wait_for_reference: no tick before the reference; the newest
state that arrived meanwhile is computed when it comes (one command, that state's stamp), the wait
is warned about on the wall clock only, and the status says so before and after."""

import numpy as np

from scheduler_port import PERIOD_NS, make
from ddarm_idic.core.reference import SampledReference


def test_the_newest_held_state_ticks_when_the_reference_arrives():
    scheduler, port, logger, wall = make("lockstep", wait_for_reference=True)
    assert scheduler.status.holding_for_reference
    scheduler.on_state(port.state(0))
    scheduler.on_state(port.state(PERIOD_NS))  # the newest replaces the one before
    wall.now += 3.0
    scheduler.on_watchdog()
    assert port.commands == []
    assert "has waited 3.0 s (wall) for /idic/reference (wait_for_reference)" in logger.text()

    times = np.array([0.0, 1.0])
    points = np.array([[0.2, 0.0], [0.3, 0.0]])
    zeros = np.zeros((2, 2))
    scheduler.on_reference(SampledReference(times, points, zeros, zeros), 0)
    assert [stamp for stamp, _ in port.commands] == [PERIOD_NS]
    assert "reference: 2 points over 1.000 s, start time 0.000000 s" in logger.text()
    values = port.statuses[-1][2]
    assert values["holding_for_reference"] == "false" and values["reference"] == "received"
    assert values["state_input"] == "valid"
