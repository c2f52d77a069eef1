"""controller_law from the node: started with ``-p controller_law:=LAW``, the controller commands the
core's ``IdicController(law=LAW)`` torque for the same states (a check of the wiring, not of the law:
the laws have their own tests against independent derivations).

The test plays the lockstep simulator (test_controller_harness.FakeArm): a hold tick before any
reference (null motion only damped) and a tick on the circle with a measured force.  The same ticks
under IDIC give other torques, so a node that ignored the parameter would fail.
"""

import numpy as np
import pytest

from conftest import wait_until
from test_controller_harness import DQ0, NO_JOIN, PERIOD_NS, Q0, FakeArm, expected_controller
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.trajectory import CirclePath


def core_ticks(core, ticks):
    """The core's torques for the ticks [(q, dq, f, reference, secondary)], in order (one
    controller: its transported null basis carries over from tick to tick, as in the node)."""
    return [core.compute(q, dq, f, reference, secondary).tau for q, dq, f, reference, secondary in ticks]


@pytest.mark.parametrize("law", ["projected_osc", "no_null_control"])
def test_node_runs_the_chosen_law(nodes, ros_env, law):
    ctl = nodes.start("idic_controller", "-p", f"controller_law:={law}", *NO_JOIN)
    arm = FakeArm(ros_env)
    try:
        arm.wait_for_controller(log=lambda: nodes.log_text(ctl))
        assert f"law {law} (" in nodes.log_text(ctl)
        zero = np.zeros(2)
        force = np.array([4.0, -1.5, 0.0])  # base_link frame: used as is
        hold = TaskReference(end_effector_position(expected_controller().arm, Q0), zero, zero)

        path = CirclePath()
        times = np.arange(0.0, path.duration + 1e-9, 1.0 / 250.0)
        samples = [path.sample(t) for t in times]
        start_ns = 500_000_000
        stamp = 375 * PERIOD_NS  # 1.0 s into the path
        q1, dq1 = Q0 + np.array([0.02, -0.03, 0.01]), np.array([-0.4, 0.6, 0.2])
        ticks = [
            (Q0, DQ0, force[:2], hold, False),
            (q1, dq1, force[:2], TaskReference(*path.sample((stamp - start_ns) * 1e-9)), True),
        ]
        want = core_ticks(expected_controller(law=law), ticks)
        idic = core_ticks(expected_controller(law="idic"), ticks)
        assert max(np.abs(w - i).max() for w, i in zip(want, idic)) > 0.1  # the law matters here

        np.testing.assert_allclose(arm.tick(0, Q0, DQ0, force=force, frame_id="base_link"), want[0],
                                   rtol=0, atol=1e-9)
        arm.publish_reference(start_ns, times, *([s[j] for s in samples] for j in range(3)))
        assert wait_until(lambda: "reference: 1501 points" in nodes.log_text(ctl), 10.0)
        # the interpolated reference differs from the closed form by ~1e-9 m/s^2
        np.testing.assert_allclose(arm.tick(stamp, q1, dq1, force=force, frame_id="base_link"), want[1],
                                   rtol=0, atol=1e-6)
        assert arm.get_parameters("controller_law") == [law]
    finally:
        arm.close()
    assert nodes.stop(ctl) == 0
