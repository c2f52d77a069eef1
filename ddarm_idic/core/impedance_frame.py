"""Impedance gains given in the end-effector frame, rotated into the base frame at every tick:
K_d = R_t K_ee R_tᵀ, B_d = R_t B_ee R_tᵀ (R_t: the task rows of diag(R, R)).
Derivation and what it does to eqs. 28-29: docs/equations.md, "Gains in the end-effector frame".
"""

from __future__ import annotations

import numpy as np

from .kinematics import end_effector_pose
from .laws.interface import ImpedanceGains

IMPEDANCE_FRAMES = ("base", "end_effector")
#: Configurations (seeded) at which a task's rows are checked to be closed under R.
FRAME_CHECK_SAMPLES = 16


def task_rotation(axes, R: np.ndarray) -> np.ndarray:
    """R_t (m x m): rows and columns ``axes`` of diag(R, R), the rotation R (base <- end-effector)
    acting on the task rows (position rows by R, orientation rows by R).  A rotation matrix when
    the rows are closed under R: x, y, z (with or without rx, ry, rz); x, y (and rz) of an arm
    that turns about z only, where R_t is the planar rotation."""
    axes = np.asarray(axes, dtype=int)
    six = np.zeros((6, 6))
    six[:3, :3] = R
    six[3:, 3:] = R
    return six[np.ix_(axes, axes)]


def _rotated(R_t, A):
    A = R_t @ A @ R_t.T
    return 0.5 * (A + A.T)  # exactly symmetric (the product is, up to rounding)


def rotated_gains(gains: ImpedanceGains, R_t: np.ndarray) -> ImpedanceGains:
    """The gains in the base frame: B_d = R_t B_ee R_tᵀ, K_d = R_t K_ee R_tᵀ; alpha, beta_N and
    kappa as they are.  Same eigenvalues as B_ee, K_ee (an orthogonal congruence): SPD stays SPD."""
    return ImpedanceGains(alpha=gains.alpha, Bd=_rotated(R_t, gains.Bd),
                          Kd=_rotated(R_t, gains.Kd), beta_N=gains.beta_N, kappa=gains.kappa)


def gains_in_base(arm, gains: ImpedanceGains, q) -> ImpedanceGains:
    """:func:`rotated_gains` with R the end-effector's rotation at q."""
    return rotated_gains(gains, task_rotation(arm.task_axes, end_effector_pose(arm, q)[1]))


def frame_unavailable(arm, samples: int = FRAME_CHECK_SAMPLES, seed: int = 0) -> str | None:
    """Why gains in the end-effector frame cannot be rotated into this arm's task rows (None: they
    can): R_t must be a rotation, checked at ``samples`` seeded configurations within the joint
    limits (+-pi where a limit is infinite)."""
    rng = np.random.default_rng(seed)
    low = np.where(np.isfinite(arm.model.lowerPositionLimit), arm.model.lowerPositionLimit, -np.pi)
    high = np.where(np.isfinite(arm.model.upperPositionLimit), arm.model.upperPositionLimit, np.pi)
    for _ in range(samples):
        q = rng.uniform(low, high)
        R_t = task_rotation(arm.task_axes, end_effector_pose(arm, q)[1])
        if not np.allclose(R_t.T @ R_t, np.eye(len(R_t)), rtol=0.0, atol=1e-9):
            return (f"the task rows {arm.task_axes.tolist()} are not closed under the "
                    "end-effector's rotation (they need x, y, z [rx, ry, rz], or x, y [rz] of an "
                    "arm that turns about z only)")
    return None
