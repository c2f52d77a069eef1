"""A reference with non-monotonic times, non-finite points or the wrong frame is rejected with
the reason; the controller keeps what it had (here: holding the first end-effector position)."""

import math

import numpy as np

from conftest import wait_until
from test_controller_harness import DQ0, NO_JOIN, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque

ZERO2 = [[0.0, 0.0]] * 3


def test_bad_references_are_rejected_and_the_hold_continues(nodes, ros_env):
    # no joining: a taken reference must show at once in the torque
    ctl = nodes.start("idic_controller", "-p", "use_force_feedback:=false", *NO_JOIN)
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        core = expected_controller()
        want = hold_torque(core, Q0, DQ0)
        np.testing.assert_allclose(arm.tick(0, Q0, DQ0), want, rtol=0, atol=1e-9)

        far = [[0.5, 0.3], [0.5, 0.3], [0.5, 0.3]]
        bad = [
            (dict(times=[0.0, 0.2, 0.1], positions=far), "times must increase strictly"),
            (dict(times=[0.0, 0.1, 0.2], positions=[[0.5, 0.3], [math.nan, 0.3], [0.5, 0.3]]),
             "position of point 1 is not finite"),
            (dict(times=[0.0, 0.1, 0.2], positions=far, frame_id="ee_link"), "is not the base frame"),
        ]
        for k, (fields, why) in enumerate(bad, start=1):
            fields.setdefault("frame_id", "base_link")
            arm.publish_reference(0, fields["times"], fields["positions"], ZERO2, ZERO2, fields["frame_id"])
            assert wait_until(lambda: why in nodes.log_text(ctl), 5.0), f"no log line saying '{why}'"
            # the same state again: still the hold torque, not a step toward (0.5, 0.3)
            np.testing.assert_allclose(arm.tick(k * PERIOD_NS, Q0, DQ0), want, rtol=0, atol=1e-9)

        # a good reference is taken
        arm.publish_reference(0, [0.0, 0.1, 0.2], far, ZERO2, ZERO2)
        assert wait_until(lambda: "reference: 3 points" in nodes.log_text(ctl), 5.0)
        cmd = arm.tick(10 * PERIOD_NS, Q0, DQ0)
        assert np.abs(np.array(cmd) - want).max() > 1.0
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
