"""Lockstep: a tick waits for the wrench with its own stamp for as long as a wrench publisher
exists, whatever the wall time (no f = 0 fallback after a timeout: sim time does not move while it
waits), warning on the wall clock; the command is then the core's torque with that force.  If the
publisher goes away while a tick waits, the tick is computed with f = 0."""

import numpy as np
from geometry_msgs.msg import WrenchStamped

from conftest import wait_until
from test_controller_harness import DQ0, PERIOD_NS, Q0, RELIABLE, FakeArm, expected_controller, hold_torque
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position


def test_tick_waits_for_its_wrench_while_the_publisher_exists(nodes, ros_env):
    ctl = nodes.start("idic_controller")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        zero = np.zeros(2)
        np.testing.assert_allclose(arm.tick(0, Q0, DQ0, force=[0.0, 0.0, 0.0]), hold_torque(core, Q0, DQ0),
                                   rtol=0, atol=1e-9)
        hold = TaskReference(end_effector_position(core.arm, Q0), zero, zero)

        # the state of the next tick, its wrench not published: longer than the old 50 ms
        # fallback and than the wall-clock warning, no command
        arm.publish_state(PERIOD_NS, Q0, DQ0)
        assert wait_until(lambda: "has waited" in nodes.log_text(ctl), 15.0), nodes.log_text(ctl)
        assert arm.no_command_for(0.3) and len(arm.commands) == 1
        f = np.array([40.0, 20.0, 0.0])
        arm.publish_wrench(PERIOD_NS, f, frame_id="base_link")
        assert arm.spin_until(lambda: len(arm.commands) == 2, 5.0)
        want = core.compute(Q0, DQ0, f[:2], hold, False).tau
        assert np.abs(want - core.compute(Q0, DQ0, zero, hold, False).tau).max() > 1.0
        np.testing.assert_allclose(arm.commands[-1][1], want, rtol=0, atol=1e-9)

        # the publisher goes away while a tick waits: that tick is computed with f = 0
        arm.publish_state(2 * PERIOD_NS, Q0, DQ0)
        assert arm.no_command_for(0.3)
        arm.node.destroy_publisher(arm.wrench_pub)
        assert arm.spin_until(lambda: len(arm.commands) == 3, 30.0)
        assert wait_until(lambda: "the wrench publisher is gone" in nodes.log_text(ctl), 5.0)
        np.testing.assert_allclose(arm.commands[-1][1], core.compute(Q0, DQ0, zero, hold, False).tau,
                                   rtol=0, atol=1e-9)
        # with no publisher, ticks do not wait at all
        arm.publish_state(3 * PERIOD_NS, Q0, DQ0)
        assert arm.spin_until(lambda: len(arm.commands) == 4, 5.0)
        # a new publisher: waiting again.  The controller reports publisher counts (status) when
        # its watchdog sees them change: a new publisher created before it saw 0 would go
        # unreported (1 -> 0 -> 1 between two checks), so the new one comes after it said 0
        assert arm.wait_for_status(lambda s: s["wrench_publishers"] == "0", 15.0), arm.status()
        arm.wrench_pub = arm.node.create_publisher(WrenchStamped, "/ft_sensor/wrench", RELIABLE)
        assert arm.wait_for_status(lambda s: s["wrench_publishers"] == "1", 30.0), arm.status()
        arm.publish_state(4 * PERIOD_NS, Q0, DQ0)
        assert arm.no_command_for(0.3)
        # neither f = 0 (no waiting, no wrench) nor the last force (40, 20) (no waiting, the
        # newest wrench, 12 ms old, within the 50 ms stale limit) gives this tick's torque
        f = np.array([-15.0, 30.0, 0.0])
        arm.publish_wrench(4 * PERIOD_NS, f, frame_id="base_link")
        assert arm.spin_until(lambda: len(arm.commands) == 5, 5.0)
        want = core.compute(Q0, DQ0, f[:2], hold, False).tau
        for other in (zero, np.array([40.0, 20.0])):
            assert np.abs(want - core.compute(Q0, DQ0, other, hold, False).tau).max() > 1.0
        np.testing.assert_allclose(arm.commands[-1][1], want, rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
