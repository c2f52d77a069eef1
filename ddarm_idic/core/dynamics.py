"""Joint-space dynamics (eq. 3): tau = H(q) q'' + n(q, q') + J^T f."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .model import ArmModel


def symmetric_from_upper(M: np.ndarray) -> np.ndarray:
    """Pinocchio's CRBA fills the upper triangle only; mirror it."""
    return np.triu(M) + np.triu(M, 1).T


def mass_matrix(arm: ArmModel, q: np.ndarray) -> np.ndarray:
    """H(q) (eq. 3), the joint inertia matrix, by the composite rigid body algorithm."""
    return symmetric_from_upper(pin.crba(arm.model, arm.data, q))


def nonlinear_torque(arm: ArmModel, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """n(q, q') (eq. 3): Coriolis, centrifugal and gravity torques (RNEA at q'' = 0)."""
    return pin.nonLinearEffects(arm.model, arm.data, q, dq).copy()


def mass_matrix_time_derivative(arm: ArmModel, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """H'(q, q') = C + C^T with Pinocchio's Coriolis matrix C (H' - 2C is skew)."""
    C = pin.computeCoriolisMatrix(arm.model, arm.data, q, dq)
    return C + C.T


def forward_dynamics(
    arm: ArmModel, q: np.ndarray, dq: np.ndarray, tau: np.ndarray
) -> np.ndarray:
    """q'' from eq. (3) for a joint torque ``tau`` that already includes -J^T f (ABA)."""
    return pin.aba(arm.model, arm.data, q, dq, tau)
