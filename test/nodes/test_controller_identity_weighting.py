"""weighting: identity (W = I, the extended impedance law of eq. 23 with the W = I decomposition)
driven from the node: the command is the core's W = I torque, which differs from IDIC's (W = H)
for the same state; switched at runtime, the next tick uses the new metric."""

import numpy as np

from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque


def test_identity_weighting_from_the_node(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", "weighting:=identity", "-p", "use_force_feedback:=false")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        identity = expected_controller()
        identity.weighting = "identity"
        inertia = expected_controller()
        q1, dq1 = Q0 + np.array([0.03, -0.02, 0.04]), np.array([0.3, 0.4, -0.5])
        want = [hold_torque(identity, Q0, DQ0), hold_torque(identity, q1, dq1)]
        other = [hold_torque(inertia, Q0, DQ0), hold_torque(inertia, q1, dq1)]
        assert np.abs(want[1] - other[1]).max() > 0.5  # W = I and W = H really differ here
        np.testing.assert_allclose(arm.tick(0, Q0, DQ0), want[0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(arm.tick(PERIOD_NS, q1, dq1), want[1], rtol=0, atol=1e-9)

        assert arm.set_parameters(weighting="inertia") == [(True, "")]
        identity.weighting = "inertia"  # the same core (its null basis history) with W = H
        np.testing.assert_allclose(arm.tick(2 * PERIOD_NS, q1, dq1), hold_torque(identity, q1, dq1),
                                   rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
