"""The general extended impedance law, eq. (23) with M_Ed = Lambda_E, and the law
``identity_weighting`` that runs it with W = I (Lambda_E not block diagonal: the contact force
reaches the null motion).  Equations: docs/equations.md; the laws compared: docs/why_idic.md.
"""

from __future__ import annotations

import numpy as np

from ..decomposition import (
    ExtendedTaskSpace,
    decompose,
    extended_inertia,
    extended_jacobian_inverse,
)
from ..kinematics import jacobian_partial_derivatives
from ..model import ArmModel
from ..null_reference import null_acceleration_reference, null_velocity_reference_from
from ..objectives import objective_gradient
from ..objectives.manipulability import manipulability, manipulability_gradient_from
from ..task import task_error
from ..terms import robot_terms
from .interface import ControlLaw, ImpedanceGains, TaskReference, Torques


def extended_impedance_torque(
    ets: ExtendedTaskSpace,
    x: np.ndarray,
    reference: TaskReference,
    dx_Nd: np.ndarray,
    ddx_Nd: np.ndarray,
    f: np.ndarray,
    gains: ImpedanceGains,
    e: np.ndarray | None = None,
) -> Torques:
    """General extended impedance law for any metric W, eq. (23) with M_Ed = Lambda_E.

    f_Ec = Lambda_E (x_Ed'' - h_E) + B_Ed e_E' + K_Ed e + (1 - alpha) f_E + alpha f_Ed + J_E^-T n,
    B_Ed = diag(B_d, beta_N Lambda_N), K_Ed = [K_d; 0], f_E = [f; 0] (eqs. 19, 21),
    f_Ed = [f_d; 0] (f_d = ``reference.force``, None: 0), tau = J_E^T f_Ec (eq. 14).
    tau_P is the task row block mapped by J^T, tau_N the null block mapped by J_N^T.
    ``e``: the task error when it is not reference.x - x (orientation rows).
    """
    m = ets.J.shape[0]
    J_E_inv = extended_jacobian_inverse(ets.J_W_pinv, ets.V)
    Lambda_E = extended_inertia(J_E_inv, ets.H)
    if e is None:
        e = reference.x - x
    de = reference.dx - ets.dx
    de_N = dx_Nd - ets.dx_N
    ddx_Ed = np.concatenate((reference.ddx, ddx_Nd))
    h_E = np.concatenate((ets.h, ets.h_N))
    inertial = Lambda_E @ (ddx_Ed - h_E)
    f_c = inertial[:m] + gains.Bd @ de + gains.Kd @ e + (1.0 - gains.alpha) * f
    if reference.force is not None:
        f_c = f_c + gains.alpha * np.asarray(reference.force, float)
    f_N = inertial[m:] + gains.beta_N * (ets.Lambda_N @ de_N)
    tau_P = ets.J.T @ f_c
    tau_N = ets.J_N.T @ f_N
    return Torques(tau=tau_P + tau_N + ets.n, tau_P=tau_P, tau_N=tau_N, n=ets.n)


def identity_weighting_tick(arm: ArmModel, q, dq, previous_V, f, reference, gains,
                            secondary_task=True):
    """Eq. (23) with W = I on the plain reference functions (decompose, manipulability), for a
    task of position rows, the Euclidean basis and the manipulability objective.

    Returns (tau, x, x', e, e', x_N', x_Nd', V, m), tau before the torque limits.
    """
    n = arm.n
    terms = robot_terms(arm, q, dq)
    x, m_value = terms.x, manipulability(terms.J)
    ets = decompose(terms, np.eye(n), np.zeros((n, n)), previous_V)
    if secondary_task:
        grad_m = manipulability_gradient_from(terms.J, jacobian_partial_derivatives(arm, q))
        dx_Nd = null_velocity_reference_from(ets.Lambda_N, ets.V, grad_m, gains.kappa)
        ddx_Nd = null_acceleration_reference(arm, q, dq, ets.V, gains.kappa)
    else:
        dx_Nd = ddx_Nd = np.zeros(arm.r)
    tau = extended_impedance_torque(ets, x, reference, dx_Nd, ddx_Nd, f, gains).tau
    return tau, x, ets.dx, reference.x - x, reference.dx - ets.dx, ets.dx_N, dx_Nd, ets.V, m_value


def identity_weighting_general_tick(setup, q, dq, previous_V, f, reference, R_d, gains,
                                    secondary_task=True):
    """:func:`identity_weighting_tick` for any task, basis and objective (``setup``: a
    :class:`.interface.LawSetup`); returns its tuple and R (None without orientation rows)."""
    arm = setup.arm
    n = arm.n
    terms = robot_terms(arm, q, dq)
    x, m_value = terms.x, manipulability(terms.J)
    ets = decompose(terms, np.eye(n), np.zeros((n, n)), previous_V, setup.basis)
    if secondary_task:
        grad = objective_gradient(setup.objective, arm, q)
        dx_Nd = null_velocity_reference_from(ets.Lambda_N, ets.V, grad, gains.kappa)
        ddx_Nd = null_acceleration_reference(arm, q, dq, ets.V, gains.kappa, setup.objective)
    else:
        dx_Nd = ddx_Nd = np.zeros(arm.r)
    e = task_error(setup.idic_terms.axes, terms.p, terms.R, np.asarray(reference.x, dtype=float),
                   R_d)
    torques = extended_impedance_torque(ets, x, reference, dx_Nd, ddx_Nd, f, gains, e=e)
    return (torques.tau, x, ets.dx, e, reference.dx - ets.dx, ets.dx_N, dx_Nd, ets.V, m_value,
            terms.R if setup.orientation else None)


class IdentityWeighting(ControlLaw):
    """``identity_weighting``: eq. (23) with W = I, any task, basis and objective."""

    name = "identity_weighting"
    description = "W = I (eq. 23, M_Ed = Lambda_E)"
    weighting = "identity"

    def tick(self, setup, q, dq, previous_V, f, reference, R_d, gains, secondary_task):
        if not setup.paper_form:
            return identity_weighting_general_tick(
                setup, q, dq, previous_V, f, reference, R_d, gains, secondary_task)
        return (*identity_weighting_tick(
            setup.arm, q, dq, previous_V, f, reference, gains, secondary_task), None)
