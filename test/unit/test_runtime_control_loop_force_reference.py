"""runtime.control_loop with a wrench reference: the tick puts f_d on the target, so the command
differs from the one without by alpha J^T f_d (eq. 28': tau_P gains alpha J^T f_d, nothing else
changes; docs/equations.md), on the planar arm (base frame) and the Panda (end-effector frame,
rotated at the tick's q); with none set the command is bit-identical to the plain tick."""

import numpy as np

from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_pose, jacobian
from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.runtime.command_shaper import CommandShaper
from ddarm_idic.runtime.control_loop import ControlLoop
from ddarm_idic.runtime.latency import StatePredictor
from ddarm_idic.runtime.reference_joiner import ReferenceJoiner
from ddarm_idic.runtime.safe_command import SafeCommand
from ddarm_idic.runtime.task_targets import joiner_dimension
from reference_source_cases import Q_PANDA, Q_PLANAR, panda, planar

ALPHA = 0.8


def loop_for(arm):
    m = arm.m
    gains = ImpedanceGains(alpha=ALPHA, Bd=60.0 * np.eye(m), Kd=900.0 * np.eye(m))
    order = list(range(arm.n))[::-1]  # joints order reversed: the command is reordered too
    limits = np.full(arm.n, 1e4)
    return ControlLoop(arm, IdicController(arm, gains, torque_limits=limits),
                       ReferenceJoiner(joiner_dimension(arm)), CommandShaper(order, 0.004),
                       SafeCommand(arm, "zero_torque", np.zeros(arm.n), limits),
                       StatePredictor(arm)), order


def test_planar_base_frame_f_d_adds_alpha_J_transpose_f_d():
    arm = planar()
    (plain, order), (pressing, _), (unset, _) = loop_for(arm), loop_for(arm), loop_for(arm)
    assert pressing.force_reference.offer("base_link", (20.0, -4.0, 7.0), (0, 0, 0)) is None
    dq = np.array([0.3, -0.2, 0.5])
    f = np.array([3.0, -1.0])
    for k, q in enumerate((Q_PLANAR, Q_PLANAR + (0.01, -0.02, 0.01))):
        a = plain.tick(q, dq, f, k * 4_000_000)
        b = pressing.tick(q, dq, f, k * 4_000_000)
        c = unset.tick(q, dq, f, k * 4_000_000)
        assert b.out is not None and b.failure is None
        extra = ALPHA * jacobian(arm, q).T @ np.array([20.0, -4.0])
        np.testing.assert_allclose(np.subtract(b.command, a.command), extra[order],
                                   rtol=0, atol=1e-9)
        assert c.command == a.command  # nothing set: the plain tick, bit for bit


def test_panda_end_effector_frame_f_d_turns_with_the_hand():
    arm = panda()
    (plain, order), (pressing, _) = loop_for(arm), loop_for(arm)
    force, torque = np.array([0.0, 0.0, 15.0]), np.array([0.0, 0.5, 0.0])
    assert pressing.force_reference.offer("panda_hand_tcp", force, torque) is None
    dq = np.linspace(-0.2, 0.2, 7)
    for k, q in enumerate((Q_PANDA, Q_PANDA + 0.05)):
        a = plain.tick(q, dq, np.zeros(6), k * 4_000_000)
        b = pressing.tick(q, dq, np.zeros(6), k * 4_000_000)
        R = end_effector_pose(arm, q)[1]
        extra = ALPHA * jacobian(arm, q).T @ np.concatenate((R @ force, R @ torque))
        np.testing.assert_allclose(np.subtract(b.command, a.command), extra[order],
                                   rtol=0, atol=1e-8)
