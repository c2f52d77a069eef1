"""Pieces more than one law uses: the task force F of eq. (28), the dynamically consistent
inverse Jbar = J_H^+ (eq. 7 with W = H) and the compiled W = H terms of a tick.
Equations: docs/equations.md; the laws side by side: docs/why_idic.md.
"""

from __future__ import annotations

import numpy as np

from ..idic_terms import IdicTerms, idic_terms_arrays
from .interface import ImpedanceGains, TaskReference


def task_force(Lambda, h, x, dx, reference: TaskReference, f, gains: ImpedanceGains) -> np.ndarray:
    """F = Lambda (x_d'' - h) + B_d e' + K_d e + (1 - alpha) f + alpha f_d: the braces of eq. (28)
    plus its force terms, so that tau_P = J^T F (f_d = ``reference.force``, None: 0)."""
    e = reference.x - x
    de = reference.dx - dx
    F = Lambda @ (reference.ddx - h) + gains.Bd @ de + gains.Kd @ e + (1.0 - gains.alpha) * f
    return F if reference.force is None else F + gains.alpha * np.asarray(reference.force, float)


def dynamically_consistent_inverse(J: np.ndarray, H: np.ndarray) -> np.ndarray:
    """Jbar = H^-1 J^T Lambda, Lambda = (J H^-1 J^T)^-1 (n x m): J_W^+ of eq. (7) with W = H."""
    Hinv_Jt = np.linalg.solve(H, J.T)
    return Hinv_Jt @ np.linalg.inv(J @ Hinv_Jt)


def manipulability_joint_velocity(H: np.ndarray, grad_m: np.ndarray, kappa: float) -> np.ndarray:
    """q_ref' = kappa H^-1 grad m: the joint velocity whose W = H null part is V x_Nd'."""
    return kappa * np.linalg.solve(H, grad_m)


def inertia_terms(idic_terms: IdicTerms, q, dq, previous_V, gains, secondary_task):
    """The W = H terms of the tick (compiled :func:`.idic_terms.idic_terms_arrays`) and J6."""
    args = idic_terms.pinocchio_terms(q, dq, previous_V, secondary_task)
    return idic_terms_arrays(*args, float(gains.kappa), *idic_terms.options(q)), args[4]
