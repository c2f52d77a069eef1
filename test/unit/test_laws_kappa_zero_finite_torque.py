"""kappa = 0 (the parameter's "null motion only damped") gives a finite torque, the torque of a
tick without the secondary task, on the compiled path of every W = H law and with both bases
and objectives.  Found and fixed: x_Nd'' divided x_Nd' by kappa, 0 / 0 = NaN, and the tick sent
the safe command instead."""

import numpy as np
import pytest

from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.model import load_arm_model

Q = np.array([1.2, -2.0, -1.4])
DQ = np.array([0.3, -0.2, 0.5])


@pytest.mark.parametrize("law, basis, objective", [
    ("idic", "euclidean", "manipulability"), ("idic", "weighted", "joint_limits"),
    ("projected_osc", "euclidean", "manipulability"),
    ("no_null_control", "euclidean", "manipulability"),
])
def test_kappa_zero_is_the_damped_null_motion(law, basis, objective):
    arm = load_arm_model()
    reference = TaskReference(end_effector_position(arm, Q) + 0.01, np.zeros(2), np.zeros(2))
    controller = IdicController(arm, ImpedanceGains(kappa=0.0), law=law, basis=basis,
                                objective=objective)
    out = controller.compute(Q, DQ, np.zeros(2), reference, True)
    controller.reset()
    hold = controller.compute(Q, DQ, np.zeros(2), reference, False)
    assert np.isfinite(out.tau_unclipped).all()
    np.testing.assert_allclose(out.tau_unclipped, hold.tau_unclipped, rtol=0.0, atol=1e-12)
    assert np.array_equal(out.dx_Nd, np.zeros(arm.r))
