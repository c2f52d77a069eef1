"""runtime.scheduler, lockstep: a re-publication of the last tick's state is answered with the
cached command (the command only, not a new tick or record) on its 3rd re-publication, or on the
first when no command subscriber was matched at the send."""

from scheduler_port import PERIOD_NS, make


def test_the_cached_command_is_resent_when_the_simulator_lacks_it():
    scheduler, port, _, _ = make("lockstep")
    tick = port.state(0)
    scheduler.on_state(tick)
    first = port.commands[0][1]
    scheduler.on_state(tick)
    scheduler.on_state(tick)
    assert port.resent == []
    scheduler.on_state(tick)  # the 3rd re-publication since the send
    assert port.resent == [first] and len(port.commands) == 1

    port.matched = False  # nobody listened when the next command went out
    tick = port.state(PERIOD_NS)
    scheduler.on_state(tick)
    scheduler.on_state(tick)
    assert port.resent == [first, port.commands[1][1]] and len(port.commands) == 2
