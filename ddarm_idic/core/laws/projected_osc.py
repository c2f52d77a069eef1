"""``projected_osc``: the classical operational-space impedance with a dynamically consistent
null-space projection of a secondary torque (Khatib; Franka's cartesian impedance example,
robosuite's OSC): tau = J^T F + n + (I - J^T Jbar^T) tau_0,
tau_0 = H beta_N (kappa H^-1 grad m - q').
Why this tau_0 and its gains: docs/why_idic.md; equations: docs/equations.md.
"""

from __future__ import annotations

import numpy as np

from ..chain_derivatives import manipulability_gradient as chain_manipulability_gradient
from ..idic_terms import pseudoinverse_and_manipulability
from .common import (
    dynamically_consistent_inverse,
    inertia_terms,
    manipulability_joint_velocity,
    task_force,
)
from .interface import ControlLaw, ImpedanceGains, Torques


def null_torque_projector(J: np.ndarray, H: np.ndarray) -> np.ndarray:
    """N = I - J^T Jbar^T (n x n): torques N tau_0 cause no task acceleration (J H^-1 N = 0)."""
    return np.eye(J.shape[1]) - J.T @ dynamically_consistent_inverse(J, H).T


def projected_osc_secondary_torque(H, dq, grad_m, gains: ImpedanceGains, secondary_task=True):
    """tau_0 = H beta_N (q_ref' - q'), q_ref' = kappa H^-1 grad m; without the secondary task
    q_ref' = 0 (the self-motion is only damped, like IDIC's x_Nd' = 0)."""
    target = manipulability_joint_velocity(H, grad_m, gains.kappa) if secondary_task else 0.0
    return gains.beta_N * (H @ (target - dq))


def projected_osc_torque(J, H, n, Lambda, h, x, dx, dq, grad_m, reference, f, gains,
                         secondary_task=True) -> Torques:
    """tau = J^T F + n + (I - J^T Jbar^T) tau_0.

    tau_P = J^T F is eq. (28); tau_N = (I - J^T Jbar^T) tau_0 the projected secondary torque.
    """
    tau_P = J.T @ task_force(Lambda, h, x, dx, reference, f, gains)
    tau_0 = projected_osc_secondary_torque(H, dq, grad_m, gains, secondary_task)
    tau_N = null_torque_projector(J, H) @ tau_0
    return Torques(tau=tau_P + tau_N + n, tau_P=tau_P, tau_N=tau_N, n=n)


def projected_osc_tick(idic_terms, q, dq, previous_V, f, reference, gains, secondary_task=True):
    """:func:`projected_osc_torque` with grad m from the serial-chain formula.

    Returns (tau, x, x', e, e', x_N', x_Nd', V, m), tau before the torque limits.
    """
    (x, J, H, n, Lambda, V, _dV, dx, dx_N, h, _h_N, _Lambda_N, m_value, dx_Nd, _ddx_Nd), J6 = (
        inertia_terms(idic_terms, q, dq, previous_V, gains, secondary_task))
    J_pinv, m_chol = pseudoinverse_and_manipulability(J)
    grad_m = chain_manipulability_gradient(J6, idic_terms.axes, J_pinv, m_chol)
    tau = projected_osc_torque(J, H, n, Lambda, h, x, dx, dq, grad_m, reference, f, gains,
                               secondary_task).tau
    return tau, x, dx, reference.x - x, reference.dx - dx, dx_N, dx_Nd, V, m_value


class ProjectedOsc(ControlLaw):
    """``projected_osc`` on tasks of position rows with the manipulability objective."""

    name = "projected_osc"
    description = "operational-space impedance + dynamically consistent null projection"
    weighting = "inertia"
    position_manipulability_only = True

    def tick(self, setup, q, dq, previous_V, f, reference, R_d, gains, secondary_task):
        return (*projected_osc_tick(
            setup.idic_terms, q, dq, previous_V, f, reference, gains, secondary_task), None)
