"""runtime.safe_command: zero_torque is zero; hold is gravity compensation plus joint damping:
with the arm at rest it is exactly the torque that keeps it at rest (aba gives q'' = 0, an
independent check), moving it damps the motion; while stale it is evaluated on the model's
prediction of the arm under itself, whose kinetic energy only decays (d/dt 1/2 q'^T H q' =
-q'^T D q' with gravity compensated) down to rest."""

import numpy as np
import pinocchio as pin

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.runtime.safe_command import SafeCommand

Q = np.array([1.4265, -2.1990, -1.1685])
D = np.array([10.0, 5.0, 1.0])


def vertical_arm():
    """The package's arm turned vertical: gravity in the plane of motion."""
    return load_arm_model(gravity=[0.0, -9.81, 0.0])


def test_zero_torque_is_zero():
    safe = SafeCommand(vertical_arm(), "zero_torque", D)
    np.testing.assert_array_equal(safe.torque(Q, np.ones(3)), 0.0)
    np.testing.assert_array_equal(safe.torque(Q, np.ones(3), 2.0), 0.0)


def test_hold_keeps_a_resting_arm_at_rest_and_damps_a_moving_one():
    arm = vertical_arm()
    safe = SafeCommand(arm, "hold", D)
    tau = safe.torque(Q, np.zeros(3))
    assert np.abs(tau).max() > 5.0  # gravity really loads this configuration
    ddq = pin.aba(arm.model, arm.model.createData(), Q, np.zeros(3), tau)
    np.testing.assert_allclose(ddq, 0.0, atol=1e-9)
    dq = np.array([0.5, -0.3, 0.8])
    np.testing.assert_allclose(safe.torque(Q, dq) - tau, -D * dq, atol=1e-12)


def test_stale_hold_follows_the_arm_it_predicts_to_rest():
    arm = vertical_arm()
    safe = SafeCommand(arm, "hold", D)
    dq0 = np.array([0.5, -0.3, 0.8])
    data = arm.model.createData()
    energies, damping = [], []
    for elapsed in np.arange(0.0, 3.0, 0.05):
        tau = safe.torque(Q, dq0, elapsed)
        q, dq = safe._q if elapsed else Q, safe._dq if elapsed else dq0
        H = pin.crba(arm.model, data, q)
        H = np.triu(H) + np.triu(H, 1).T
        # the predicted arm's kinetic energy: gravity compensated, the damping only dissipates
        energies.append(0.5 * dq @ H @ dq)
        damping.append(np.abs(tau - safe.gravity(q)).max())
    assert all(b <= a + 1e-9 for a, b in zip(energies, energies[1:]))
    assert damping[0] > 1.0 and damping[-1] < 1e-2 * damping[0]  # the damping term dies out
    assert np.abs(safe._dq).max() < 1e-2


def test_hold_is_clipped_to_the_torque_limits():
    safe = SafeCommand(vertical_arm(), "hold", D * 1e4, torque_limits=np.array([5.0, 5.0, 5.0]))
    tau = safe.torque(Q, np.array([1.0, -1.0, 1.0]))
    assert np.abs(tau).max() == 5.0
