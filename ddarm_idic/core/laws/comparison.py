"""The null-velocity error every law is measured by: ||q_h' - q_hd'||_H in the IDIC frame
(W = H), q_h' = (I - Jbar J) q' = V x_N', q_hd' = kappa (I - Jbar J) H^-1 grad m = V x_Nd'.
Coordinate-free, in sqrt(J); why: docs/why_idic.md.
"""

from __future__ import annotations

import numpy as np

from .common import dynamically_consistent_inverse, manipulability_joint_velocity


def null_velocity_error_h(J, H, dq, grad_m, kappa, secondary_task=True) -> float:
    """||q_h' - q_hd'||_H, the common null-velocity error of the comparison.

    q_h' - q_hd' = (I - Jbar J) (q' - kappa H^-1 grad m); without the secondary task the
    reference is 0.
    """
    target = manipulability_joint_velocity(H, grad_m, kappa) if secondary_task else 0.0
    delta = dq - target
    delta = delta - dynamically_consistent_inverse(J, H) @ (J @ delta)
    return float(np.sqrt(max(delta @ (H @ delta), 0.0)))
