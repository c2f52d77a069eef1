"""The comparison's common null-velocity error ||q_h' - q_hd'||_H, against its definitions.

At random states, with V the unit null vector of J from the SVD (either sign) and W = H:
* it equals sqrt(Lambda_N) |x_Nd' - x_N'| with x_N' = Lambda_N^-1 V^T H q' (eq. 10) and
  x_Nd' = kappa Lambda_N^-1 V^T grad m (section 5): IDIC's own error, in sqrt(J);
* it is zero for q' = Jbar x' + V x_Nd' whatever the task velocity x' (only the null part
  counts), and for a law that tracks x_Nd' in the W = I frame, q' = J^+ x' + V x_Nd', it is
  ||(J^+ - Jbar) x'||_H: the difference of the two frames, which grows with x';
* without the secondary task the reference is 0: it is the H-norm of (I - Jbar J) q'.
"""

import numpy as np
import pytest

from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.laws import null_velocity_error_h
from ddarm_idic.core.objectives.manipulability import manipulability_gradient
from core_cases import ARM, random_states

KAPPA = 100.0


def h_norm(v, H):
    return float(np.sqrt(v @ H @ v))


@pytest.mark.parametrize("q, dq, _ddq", random_states(6, seed=123))
def test_common_null_error_against_its_definitions(q, dq, _ddq):
    J, H, g = jacobian(ARM, q), mass_matrix(ARM, q), manipulability_gradient(ARM, q)
    for sign in (1.0, -1.0):
        v = sign * np.linalg.svd(J)[2][-1]
        Lambda_N = v @ H @ v
        dx_N = (v @ H @ dq) / Lambda_N
        dx_Nd = KAPPA * (v @ g) / Lambda_N
        np.testing.assert_allclose(null_velocity_error_h(J, H, dq, g, KAPPA),
                                   np.sqrt(Lambda_N) * abs(dx_Nd - dx_N), rtol=1e-10)

    Hinv = np.linalg.inv(H)
    Jbar = Hinv @ J.T @ np.linalg.inv(J @ Hinv @ J.T)
    J_pinv = np.linalg.pinv(J)
    v = np.linalg.svd(J)[2][-1]
    reference = v * (KAPPA * (v @ g) / (v @ H @ v))  # V x_Nd'

    dx = J @ dq
    assert null_velocity_error_h(J, H, Jbar @ dx + reference, g, KAPPA) < 1e-9 * h_norm(dq, H)
    np.testing.assert_allclose(null_velocity_error_h(J, H, J_pinv @ dx + reference, g, KAPPA),
                               h_norm((J_pinv - Jbar) @ dx, H), rtol=1e-8)
    homogeneous = dq - Jbar @ dx
    np.testing.assert_allclose(null_velocity_error_h(J, H, dq, g, KAPPA, secondary_task=False),
                               h_norm(homogeneous, H), rtol=1e-10)
