"""Lockstep tick rule (docs/interfaces.md 5): one tick per control period of state time, states
in between ignored, a re-published tick state answered with the cached command (at most once
per 50 ms), a wrench publisher waited for."""

import time

import numpy as np

from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm

HALF_STEP_NS = 20_000


def test_ticks_follow_the_state_stamps(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "state_timeout:=30.0")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller()
        first = arm.tick(0, Q0, DQ0, force=[0.0, 0.0, 0.0])

        # integration steps between ticks: no command, whatever the state says
        for k in range(1, 6):
            arm.publish_wrench(k * 40_000, [0.0, 0.0, 0.0])
            arm.publish_state(k * 40_000, Q0 + 0.1, -DQ0)
        assert arm.no_command_for(0.3)

        # the tick state re-published (simulator waiting): the cached command, not recomputed
        arm.publish_state(0, Q0 + 0.2, DQ0)
        assert arm.spin_until(lambda: len(arm.commands) == 2, 2.0)
        assert arm.commands[1][1] == first
        # ... and at most once per 50 ms of wall time
        start = time.monotonic()
        while time.monotonic() - start < 0.2:
            arm.publish_state(0, Q0, DQ0)
            arm.spin_for(0.005)
        arm.spin_for(0.1)
        resent = [t for t, c in arm.commands[2:] if c == first]
        assert 1 <= len(resent) <= 5
        assert all(b - a >= 0.045 for a, b in zip(resent, resent[1:]))

        # one period minus half a step later is the next tick; with a wrench publisher the
        # tick waits for the wrench of its own stamp (published after the state here)
        count = len(arm.commands)
        stamp = PERIOD_NS - HALF_STEP_NS
        arm.publish_state(stamp, Q0, DQ0)
        assert arm.no_command_for(0.02)
        arm.publish_wrench(stamp, [0.0, 0.0, 0.0])
        assert arm.spin_until(lambda: len(arm.commands) > count, 2.0)
        assert np.all(np.isfinite(arm.commands[-1][1]))
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
