"""impedance_frame: end_effector: the stiffness the arm shows in the base frame is R K_ee Rᵀ.

The static task force is recovered from the torque alone, F = (J Jᵀ)⁻¹ J (τ − g(q)) (at rest,
null motion only damped: τ = Jᵀ F + g), for small displacements from the target:
* the Panda (pose task, hand turned away from every base axis): a displacement of ε along the
  hand's own axis k (a translation along R e_k, or a rotation ε about it) gives the force (moment)
  K_ee[k] ε along that axis and nothing else, so the stiffness matrix seen in base, assembled
  from those six responses, is R_t K_ee R_tᵀ, R_t = diag(R, R);
* the planar arm through the controller runtime (the node's tick): F = R(θ) K_ee R(θ)ᵀ e with
  θ = q1 + q2 + q3 (all joints turn about z), built by hand, not from the model.
With impedance_frame base the same displacements give K_ee e (not rotated)."""

import numpy as np
import pinocchio as pin

from scheduler_port import make
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.impedance_frame import gains_in_base
from ddarm_idic.core.kinematics import LWA, end_effector_pose, end_effector_position
from ddarm_idic.core.laws import ImpedanceGains, TaskReference
from ddarm_idic.core.robots import load_named_arm

EPS = 1e-3
K_EE = np.array([300.0, 900.0, 2700.0, 40.0, 20.0, 8.0])
B_EE = np.array([40.0, 60.0, 90.0, 4.0, 3.0, 0.5])


def static_force(arm, q, tau):
    """F with τ − g(q) = Jᵀ F (J: the task rows of the frame Jacobian, base-aligned)."""
    J = pin.computeFrameJacobian(arm.model, arm.data, q, arm.ee_frame_id, LWA)[arm.task_axes]
    g = pin.computeGeneralizedGravity(arm.model, arm.data, q)
    return np.linalg.solve(J @ J.T, J @ (tau - g))


def test_panda_hand_axes_stiffness_is_rotated():
    arm = load_named_arm("panda", "pose")
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.9, 2.0, 1.5])
    p, R = end_effector_pose(arm, q)
    assert np.abs(R).max() < 0.85  # every hand axis > 30 deg away from every base axis
    ee_gains = ImpedanceGains(alpha=0.8, Bd=np.diag(B_EE), Kd=np.diag(K_EE))
    core = IdicController(arm, torque_limits=np.full(7, 1e6))
    zero, dq = np.zeros(6), np.zeros(7)
    seen = np.empty((6, 6))
    for frame in ("end_effector", "base"):
        for k in range(6):
            axis = R[:, k % 3]
            if k < 3:
                reference = TaskReference(p + EPS * axis, zero, zero, R)
            else:
                reference = TaskReference(p, zero, zero, pin.exp3(EPS * axis) @ R)
            core.gains = gains_in_base(arm, ee_gains, q) if frame == "end_effector" else ee_gains
            core.reset()
            F = static_force(arm, q, core.compute(q, dq, zero, reference, False).tau)
            if frame == "end_effector":
                want = np.zeros(6)
                want[3 * (k // 3):3 * (k // 3) + 3] = K_EE[k] * EPS * axis  # along the hand axis
                np.testing.assert_allclose(F, want, rtol=0, atol=1e-7 * K_EE[k] * EPS + 1e-9)
                seen[:, k] = F / EPS  # the response to e = EPS * (R_t)[:, k]
            else:  # base: K_ee acts on base axes, so the force leaves the hand axis
                e = EPS * np.concatenate((axis, np.zeros(3)) if k < 3 else (np.zeros(3), axis))
                np.testing.assert_allclose(F, K_EE * e, rtol=0, atol=1e-7)
                assert np.linalg.norm(F - K_EE[k] * e) > 0.1 * K_EE[k] * EPS
    R_t = np.zeros((6, 6))
    R_t[:3, :3] = R_t[3:, 3:] = R
    # seen R_t = R_t K_ee  =>  seen = R_t K_ee R_tᵀ
    np.testing.assert_allclose(seen @ R_t.T, R_t @ np.diag(K_EE) @ R_t.T, rtol=0, atol=1e-5)


def test_planar_runtime_tick_uses_the_planar_rotation():
    k_ee = np.array([400.0, 2500.0])
    for frame in ("end_effector", "base"):
        scheduler, port, _, _ = make("lockstep", impedance_frame=frame,
                                     Kd=k_ee.tolist(), use_force_feedback=False)
        rt = scheduler.rt
        arm = rt.arm
        q0 = np.array([1.4265, -2.1990, -1.1685])
        scheduler.on_state(port.state(0, q0, np.zeros(3)))  # the hold point x(q0)
        for k, dq in enumerate((np.array([0.002, 0.0, -0.001]), np.array([-0.001, 0.003, 0.002]))):
            q = q0 + dq
            scheduler.on_state(port.state((k + 1) * 4_000_000, q, np.zeros(3)))
            tau = np.array(port.commands[-1][1])
            e = end_effector_position(arm, q0) - end_effector_position(arm, q)
            F = static_force(arm, q, tau)
            theta = q.sum()
            Rz = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
            K = Rz @ np.diag(k_ee) @ Rz.T if frame == "end_effector" else np.diag(k_ee)
            np.testing.assert_allclose(F, K @ e, rtol=0, atol=1e-6 * np.abs(K @ e).max())
            # in the hand's own coordinates the stiffness is the diagonal K_ee
            if frame == "end_effector":
                np.testing.assert_allclose(Rz.T @ F, k_ee * (Rz.T @ e), rtol=1e-6, atol=1e-9)
            else:
                assert np.linalg.norm(Rz.T @ F - k_ee * (Rz.T @ e)) > 0.1 * np.linalg.norm(F)
