"""The control law is fixed at start-up: ``controller_law`` is read-only, and the deprecated runtime
``weighting`` switch cannot contradict it (projected_osc has no W = I form); restating the law's own
metric is accepted.  Afterwards the node still commands the start-up law's torque."""

import numpy as np

from test_controller_harness import DQ0, PERIOD_NS, Q0, FakeArm, expected_controller, hold_torque

LAW = "projected_osc"


def test_controller_law_cannot_change_at_runtime(nodes, ros_env):
    ctl = nodes.start("idic_controller", "-p", f"controller_law:={LAW}", "-p", "use_force_feedback:=false")
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller()
        core = expected_controller(law=LAW)
        np.testing.assert_allclose(arm.tick(0, Q0, DQ0), hold_torque(core, Q0, DQ0), rtol=0, atol=1e-9)

        (ok, reason), = arm.set_parameters(controller_law="idic")
        assert not ok and "read-only" in reason, reason
        (ok, reason), = arm.set_parameters(weighting="identity")
        assert not ok and "contradicts controller_law 'projected_osc'" in reason, reason
        assert arm.set_parameters(weighting="inertia") == [(True, "")]  # its own metric: no change
        assert arm.get_parameters("controller_law", "weighting") == [LAW, "inertia"]

        q1, dq1 = Q0 + np.array([0.03, -0.02, 0.04]), np.array([0.3, 0.4, -0.5])
        want = hold_torque(core, q1, dq1)
        assert np.abs(want - hold_torque(expected_controller(law="idic"), q1, dq1)).max() > 0.1
        np.testing.assert_allclose(arm.tick(PERIOD_NS, q1, dq1), want, rtol=0, atol=1e-9)
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
