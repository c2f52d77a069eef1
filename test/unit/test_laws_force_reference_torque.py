"""The desired contact force f_d in the torque (docs/equations.md, "Desired contact force"):

* for every law, at random moving states of the planar arm and of the Panda, the torque with
  f_d minus the torque without it is alpha J^T f_d (eq. 28 with alpha (f - f_d) in eq. 20),
  J the closed-form Jacobian of the planar arm (``core_cases``) or the Panda's reference
  Jacobian;
* at rest at a pose whose Jacobian is written out by hand, with the measured force the
  derivation predicts for steady contact, f = f_d + K_d e / alpha, every law commands exactly
  tau = J^T f, the torque that holds the arm still against that force (the planar arm's
  gravity is normal to its plane: n = 0 at rest), for e = 0 (f = f_d) and for the target 5 mm
  behind the surface.
"""

import numpy as np
import pytest

from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.kinematics import end_effector_pose, jacobian
from ddarm_idic.core.laws import LAW_BY_NAME, LAWS, ImpedanceGains, TaskReference
from ddarm_idic.core.scenario import panda_gains
from core_cases import ARM, closed_form_tip_jacobian, random_states
from panda_cases import panda
from panda_cases import random_states as panda_random_states

GAINS = ImpedanceGains()  # alpha = 0.8, B_d = 60 I, K_d = 900 I (eq. 30)


def torque_pair(arm, gains, options, q, dq, f, reference, f_d):
    """tau (before the limits) without and with f_d, each from a fresh controller."""
    taus = []
    for force in (None, f_d):
        controller = IdicController(arm, gains, **options)
        with_force = TaskReference(reference.x, reference.dx, reference.ddx, reference.rotation,
                                   force=force)
        taus.append(controller.compute(q, dq, f, with_force).tau_unclipped)
    return taus


@pytest.mark.parametrize("law", LAWS)
def test_planar_torque_gains_alpha_j_transpose_f_d(law):
    rng = np.random.default_rng(3)
    for q, dq, _ddq in random_states(8, seed=23):
        f = rng.uniform(-50.0, 50.0, 2)
        f_d = rng.uniform(-40.0, 40.0, 2)
        reference = TaskReference(rng.uniform(0.3, 0.6, 2), rng.normal(size=2), rng.normal(size=2))
        without, with_f_d = torque_pair(ARM, GAINS, {"law": law}, q, dq, f, reference, f_d)
        expected = GAINS.alpha * closed_form_tip_jacobian(q).T @ f_d
        assert np.linalg.norm(expected) > 1.0
        np.testing.assert_allclose(with_f_d - without, expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("task", ("pose", "position"))
def test_panda_torque_gains_alpha_j_transpose_f_d(task):
    arm = panda(task)
    gains = panda_gains(arm.task_axes)
    rng = np.random.default_rng(5)
    laws = [law for law in LAWS if LAW_BY_NAME[law].fits(arm.has_orientation, "manipulability")]
    assert len(laws) == (2 if arm.has_orientation else 4)
    for q, dq in panda_random_states(arm, 4, seed=31, speed=0.5):
        f = rng.uniform(-20.0, 20.0, arm.m)
        f_d = rng.uniform(-15.0, 15.0, arm.m)  # N on position rows, N m on orientation rows
        p_q, R_q = end_effector_pose(arm, q)
        reference = TaskReference(p_q[arm.position_axes] + 0.01, rng.normal(size=arm.m),
                                  np.zeros(arm.m), R_q if arm.has_orientation else None)
        expected = gains.alpha * jacobian(arm, q).T @ f_d
        for law in laws:
            for basis in ("euclidean", "weighted"):
                without, with_f_d = torque_pair(
                    arm, gains, {"law": law, "basis": basis}, q, dq, f, reference, f_d)
                np.testing.assert_allclose(with_f_d - without, expected, rtol=0, atol=1e-8)


# q = (0, pi/2, -pi/2): link 1 along x (0.4 m), link 2 along y (0.3 m), link 3 along x (0.2 m);
# the tip at (0.6, 0.3).  Column i of J is z x (tip - joint i): joints at (0, 0), (0.4, 0),
# (0.4, 0.3), so J = [[-0.3, -0.3, 0], [0.6, 0.2, 0.2]].
HAND_Q = np.array([0.0, np.pi / 2, -np.pi / 2])
HAND_TIP = np.array([0.6, 0.3])
F_D = np.array([30.0, 0.0])
# tau = J^T f for f = (f_x, 0): (-0.3 f_x, -0.3 f_x, 0)
HAND_CASES = {
    "target on the surface": (0.0, np.array([-9.0, -9.0, 0.0])),  # f = f_d = 30 N
    # f = 30 + 900 * 0.005 / 0.8 = 35.625 N
    "target 5 mm behind": (0.005, np.array([-10.6875, -10.6875, 0.0])),
}


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("case", HAND_CASES)
def test_rest_in_steady_contact_commands_j_transpose_f(law, case):
    behind, tau_by_hand = HAND_CASES[case]
    e = np.array([behind, 0.0])
    f = F_D + GAINS.Kd @ e / GAINS.alpha  # the steady contact force of the derivation
    reference = TaskReference(HAND_TIP + e, np.zeros(2), np.zeros(2), force=F_D)
    controller = IdicController(ARM, GAINS, law=law)
    out = controller.compute(HAND_Q, np.zeros(3), f, reference, secondary_task=False)
    np.testing.assert_allclose(out.x, HAND_TIP, atol=1e-12)
    np.testing.assert_allclose(out.tau, tau_by_hand, rtol=0, atol=1e-9)
