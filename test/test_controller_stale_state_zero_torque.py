"""No JointState for state_timeout (wall time): zero torque is commanded and logged; the next
valid state resumes control."""

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm


def test_stale_state_gives_zero_torque_then_resumes(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "state_timeout:=0.2", "-p", "use_force_feedback:=false")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(wrench=False)
        cmd = arm.tick(0, Q0, DQ0)
        assert np.abs(cmd).max() > 0.1
        t_last = arm.commands[-1][0]
        # nothing more from the "simulator": within about state_timeout, zero torque
        assert arm.spin_until(lambda: arm.commands[-1][1] == [0.0, 0.0, 0.0], 2.0)
        t_zero = next(t for t, c in arm.commands if c == [0.0, 0.0, 0.0])
        assert 0.2 <= t_zero - t_last < 1.0
        assert wait_until(lambda: "commanding zero torque" in nodes.log_text(ctl), 5.0)
        # lockstep: the zero command is repeated every second while stale, nothing else is sent
        count = len(arm.commands)
        arm.spin_for(1.3)
        assert len(arm.commands) > count and all(c == [0.0, 0.0, 0.0] for _, c in arm.commands[count:])

        # states come back: control resumes (zero commands may still be in flight: wait for torque)
        arm.publish_state(PERIOD_NS, Q0, DQ0)
        assert arm.spin_until(lambda: np.abs(arm.commands[-1][1]).max() > 0.1, 5.0)
        count = len(arm.commands)
        arm.spin_for(0.1)
        assert all(np.abs(c).max() > 0.1 for _, c in arm.commands[count:])  # no zero after resuming
        assert wait_until(lambda: "control resumed" in nodes.log_text(ctl), 5.0)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
