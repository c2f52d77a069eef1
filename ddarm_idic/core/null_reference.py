"""The null velocity reference of the secondary task (paper section 5).

x_Nd' = kappa Lambda_N^-1 V^T grad m(q)          (section 5, with the gain kappa)
x_Nd'' = (d x_Nd'/d q) q'                        (x_Nd' depends on q only)

grad m may be replaced by the gradient of another objective (:mod:`.objectives`); the
functions here take its name (``objective``) and, for a basis orthonormal in the inertia
(``weighted_basis``), transport V in the metric H.

x_Nd'' is a central difference of x_Nd' along the joint velocity,
[x_Nd'(q + s q') - x_Nd'(q - s q')] / (2 s): x_Nd' depends on q alone, so this is the
directional derivative up to O(s^2 |q'|^3); |s q'| = ``DIRECTIONAL_STEP`` rad. The offset
bases V are transported from the current V so they share its sign/rotation.
"""

from __future__ import annotations

import numpy as np

from .decomposition import null_inertia, null_space_basis
from .dynamics import mass_matrix
from .kinematics import jacobian, jacobian_partial_derivatives
from .model import ArmModel
from .objectives import objective_gradient
from .objectives.manipulability import manipulability_gradient_from

DIRECTIONAL_STEP = 1e-5  # rad, |s q'| for the central difference of x_Nd'


def null_velocity_reference_from(
    Lambda_N: np.ndarray, V: np.ndarray, grad_m: np.ndarray, kappa: float
) -> np.ndarray:
    """x_Nd' = kappa Lambda_N^-1 V^T grad m (section 5)."""
    return kappa * np.linalg.solve(Lambda_N, V.T @ grad_m)


def null_velocity_reference(
    arm: ArmModel, q: np.ndarray, V_reference: np.ndarray | None, kappa: float,
    objective: str = "manipulability", weighted_basis: bool = False,
):
    """(x_Nd', V) at q, with V transported from ``V_reference`` (in the metric H when
    ``weighted_basis``), for the gradient of ``objective``."""
    J = jacobian(arm, q)
    H = mass_matrix(arm, q)
    V = null_space_basis(J, V_reference, H if weighted_basis else None)
    if objective == "manipulability":
        grad = manipulability_gradient_from(J, jacobian_partial_derivatives(arm, q))
    else:
        grad = objective_gradient(objective, arm, q)
    Lambda_N = null_inertia(V, H)
    return null_velocity_reference_from(Lambda_N, V, grad, kappa), V


def null_acceleration_reference(
    arm: ArmModel, q: np.ndarray, dq: np.ndarray, V: np.ndarray, kappa: float,
    objective: str = "manipulability", weighted_basis: bool = False,
) -> np.ndarray:
    """x_Nd'' = (d x_Nd' / d q) q' by a central difference along q' (module docstring)."""
    speed = float(np.linalg.norm(dq))
    if speed < 1e-12:
        return np.zeros(V.shape[1])
    s = DIRECTIONAL_STEP / speed
    ahead, _ = null_velocity_reference(arm, q + s * dq, V, kappa, objective, weighted_basis)
    behind, _ = null_velocity_reference(arm, q - s * dq, V, kappa, objective, weighted_basis)
    return (ahead - behind) / (2.0 * s)
