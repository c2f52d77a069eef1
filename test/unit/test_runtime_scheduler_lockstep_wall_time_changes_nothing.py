"""runtime.scheduler, lockstep: the commands are a function of the inputs alone.  The same states
and wrenches, once with the wall clock standing still and once with it jumping seconds between
every call (watchdog checks and wrench polls in between), give bit-identical commands."""

import numpy as np

from scheduler_port import DQ0, PERIOD_NS, Q0, make


def run(jump):
    scheduler, port, _, wall = make("lockstep")
    port.publishers = 1
    rng = np.random.default_rng(7)
    for k in range(40):
        stamp = k * PERIOD_NS
        q = Q0 + 0.01 * rng.normal(size=3)
        tick = port.state(stamp, q, DQ0)
        if k % 3:  # the wrench is there first ...
            port.wrench(stamp, tuple(rng.normal(size=3)))
            scheduler.on_state(tick)
        else:  # ... or comes late: the tick waits
            scheduler.on_state(tick)
            wall.now += jump
            scheduler.on_watchdog()
            scheduler.on_wrench_retry()
            scheduler.on_state(tick)
            port.wrench(stamp, tuple(rng.normal(size=3)))
            scheduler.on_wrench_retry()
        wall.now += jump
        scheduler.on_watchdog()
    return port.commands


def test_commands_do_not_depend_on_the_wall_clock():
    still, jumping = run(0.0), run(7.5)
    assert len(still) == 40
    assert [s for s, _ in still] == [k * PERIOD_NS for k in range(40)]
    assert still == jumping
