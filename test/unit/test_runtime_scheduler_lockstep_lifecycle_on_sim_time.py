"""runtime.scheduler, lockstep lifecycle: an inactive controller commands nothing and holds the
newest state (the simulator waits at it); the activation ticks on it, holding the arm where it
is; a deactivation forgets the reference (a streamed target, a wrench reference) and sends the safe command at the ticks of the next
stop_ramp_time of sim time (the first after the request included: ceil(T / period) of them)
whatever the wall clock does, then none (that tick is held for the next activation, which holds
the arm where it is then).  A tick waiting for its wrench at the request gets the safe command."""

import numpy as np
import pytest

from scheduler_port import DQ0, PERIOD_NS, Q0, make, make_runtime
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.reference import SampledReference


def hold_torque(q, dq):
    """The core's torque holding x(q) at rest, null motion only damped (a core of its own)."""
    core, zero = make_runtime().controller, np.zeros(2)
    return core.compute(q, dq, zero, TaskReference(end_effector_position(core.arm, q), zero, zero),
                        False).tau


def reference():
    t = np.array([0.0, 10.0])
    x = np.array([[0.3, 0.1], [0.3, 0.1]])
    return SampledReference(t, x, np.zeros((2, 2)), np.zeros((2, 2)))


def test_lockstep_lifecycle_counts_sim_time_only():
    scheduler, port, logger, wall = make("lockstep", active=False)
    for k in range(3):  # the simulator re-publishes its waiting first tick
        scheduler.on_state(port.state(0))
        wall.now += 0.1
    assert port.commands == [] and scheduler.view.state == "inactive"
    scheduler.activate()
    assert [stamp for stamp, _ in port.commands] == [0]
    np.testing.assert_allclose(port.commands[0][1], hold_torque(Q0, DQ0), rtol=0, atol=1e-9)
    assert port.statuses[-1][2]["lifecycle"] == "active"

    scheduler.on_reference(reference(), 0)  # a reference: the arm is joined to it
    for k in range(1, 5):
        scheduler.on_state(port.state(k * PERIOD_NS))
    rt = scheduler.rt
    # then a streamed target pose drives, pressing with a wrench reference
    assert rt.source.offer_pose("base_link", (0.3, 0.05, 0.0), (0.0, 0.0, 0.0, 1.0)) is None
    assert rt.force_reference.offer("base_link", (5.0, 0.0, 0.0), (0.0, 0.0, 0.0)) is None
    for k in range(5, 10):
        scheduler.on_state(port.state(k * PERIOD_NS))
    assert rt.source.source == "target_pose" and scheduler.status.source == "target_pose"
    assert len(port.commands) == 10 and all(any(c) for _, c in port.commands)

    scheduler.deactivate(0.1)
    assert rt.joiner.reference is None and scheduler.status.reference == "none"
    assert rt.source.source == "reference" and not rt.force_reference.active
    level, message, values = port.statuses[-1]
    assert values["lifecycle"] == "inactive" and values["reference"] == "none"
    assert values["source"] == "reference"
    assert message.startswith("inactive: stopping, the safe command for 0.1 s")
    stamps = [k * PERIOD_NS for k in range(10, 40)]
    for stamp in stamps:
        wall.now += 5.0  # however long each tick takes on the wall clock
        scheduler.on_state(port.state(stamp))
    safe = port.commands[10:]
    assert [s for s, _ in safe] == stamps[:25]  # 0.1 s / 4 ms = 25 ticks, t = 40 ms .. 136 ms
    assert all(c == [0.0, 0.0, 0.0] for _, c in safe)  # zero_torque
    assert "stopped: 25 safe command(s) over 0.1 s" in logger.text()
    assert scheduler.view.state == "inactive" and not scheduler.commanding
    assert port.statuses[-1][1].startswith("inactive: not commanding")
    assert scheduler.held[1] == stamps[25] + 4 * PERIOD_NS  # the newest state, held

    q1, dq1 = Q0 + 0.02, DQ0 * 0.5
    scheduler.on_state(port.state(41 * PERIOD_NS, q1, dq1))  # where the arm is now
    scheduler.activate()
    assert port.commands[-1][0] == 41 * PERIOD_NS
    # the hold of the arm where it is now, not the forgotten reference
    np.testing.assert_allclose(port.commands[-1][1], hold_torque(q1, dq1), rtol=0, atol=1e-9)


@pytest.mark.parametrize("ramp", [0.001, 0.004, 0.0041])
def test_at_least_one_safe_command_and_ceil_of_the_ramp(ramp):
    scheduler, port, _, _ = make("lockstep")
    scheduler.on_state(port.state(0))
    scheduler.deactivate(ramp)
    for k in range(1, 6):
        scheduler.on_state(port.state(k * PERIOD_NS))
    assert len(port.commands) - 1 == max(1, int(np.ceil(ramp / 0.004 - 1e-9)))


def test_a_tick_waiting_for_its_wrench_gets_the_safe_command():
    scheduler, port, _, _ = make("lockstep")
    port.publishers = 1
    port.wrench(0)
    scheduler.on_state(port.state(0))
    scheduler.on_state(port.state(PERIOD_NS))  # waits for its wrench
    assert len(port.commands) == 1 and port.retrying
    scheduler.deactivate(0.1)
    assert port.commands[-1] == (PERIOD_NS, [0.0, 0.0, 0.0]) and not port.retrying


def test_nothing_commanded_no_stop_ramp():
    scheduler, port, logger, _ = make("lockstep", wait_for_reference=True)
    scheduler.on_state(port.state(0))  # held for the reference
    scheduler.deactivate(0.1)
    scheduler.on_reference(reference(), 0)
    for k in range(1, 5):
        scheduler.on_state(port.state(k * PERIOD_NS))
    assert port.commands == [] and "nothing was commanded" in logger.text()
