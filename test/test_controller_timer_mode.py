"""Timer mode (real arms): commands at control_rate on the node clock from the newest valid state,
whatever rate the states come at."""

import time

import numpy as np

from test_controller_harness import DQ0, Q0, FakeArm, expected_controller
from ddarm_idic.core.control_law import TaskReference
from ddarm_idic.core.kinematics import end_effector_position


def test_timer_mode_commands_at_the_control_rate(nodes, ros_env):
    ctl = nodes.start(
        "idic_controller", "-p", "mode:=timer", "-p", "use_sim_time:=false",
        "-p", "use_force_feedback:=false", "-p", "control_rate:=100.0", "-p", "state_timeout:=1.0",
    )
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(wrench=False)
        assert arm.no_command_for(0.3)  # nothing before the first state
        core = expected_controller()
        zero = np.zeros(2)
        want = core.compute(
            Q0, DQ0, zero, TaskReference(end_effector_position(core.arm, Q0), zero, zero), False
        ).tau
        # states at 10 Hz for 1.5 s (stamps from the wall clock, as a driver would)
        start = time.monotonic()
        while time.monotonic() - start < 1.5:
            arm.publish_state(time.time_ns(), Q0, DQ0)
            arm.spin_for(0.1)
        commands = [(t, c) for t, c in arm.commands if t > start + 0.5]  # the last second
        # 100 Hz timer: about 100 commands in that second, far more than the 10 states (loose
        # bounds: a shared, loaded machine delays timers)
        assert 35 <= len(commands) <= 150, len(commands)
        for _, cmd in commands:  # the same state every time: the same torque
            np.testing.assert_allclose(cmd, want, rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
