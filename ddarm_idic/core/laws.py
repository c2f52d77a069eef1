"""The four control laws :class:`~ddarm_idic.core.controller.IdicController` can run.

Every law has the same task part as IDIC's eq. (28) in spirit (task impedance with
M_d = Lambda, force scaling alpha) and differs in how it handles the null space:

==================== ===== ================================================================
name                 W     torque
==================== ===== ================================================================
``idic``             H     eqs. (28)-(29): tau = tau_P + H V [x_Nd'' + beta_N e_N' - h_N] + n.
                           The tuned, compiled path:
                           :func:`ddarm_idic.core.controller.idic_tick_arrays`
                           (reference: :func:`ddarm_idic.core.control_law.idic_torque`).
``identity_weighting`` I   eq. (23) with M_Ed = Lambda_E and W = I: the same extended
                           impedance, but Lambda_E is not block diagonal, so the contact force
                           reaches the null motion (:func:`identity_weighting_tick`).
``projected_osc``    (H)   the classical operational-space impedance with a dynamically
                           consistent null-space projection of a secondary torque (Khatib;
                           Franka's cartesian impedance example, robosuite's OSC):
                           tau = J^T F + n + (I - J^T Jbar^T) tau_0 (:func:`projected_osc_torque`).
``no_null_control``  H     eq. (28) with tau_N = 0: the self-motion is left to itself
                           (:func:`no_null_control_torque`).
==================== ===== ================================================================

with F = Lambda (x_d'' - h) + B_d e' + K_d e + (1 - alpha) f (:func:`task_force`),
Lambda = (J H^-1 J^T)^-1 and Jbar = H^-1 J^T Lambda, the dynamically consistent inverse
(the inertia-weighted pseudoinverse J_H^+ of eq. 7 with W = H).

projected_osc's secondary torque and its gain
---------------------------------------------
tau_0 = H beta_N (q_ref' - q'),   q_ref' = kappa H^-1 grad m,

a joint-velocity servo towards the manipulability gradient, scaled by H (as robosuite's
null-space posture torque).  Its gains are IDIC's beta_N and kappa, and they make the
two laws' null motion the same up to IDIC's feed-forward: the dynamically consistent
null part of q_ref' is (I - Jbar J) kappa H^-1 grad m = kappa V Lambda_N^-1 V^T grad m
= V x_Nd' (IDIC's reference of section 5, since V Lambda_N^-1 V^T = H^-1 - Jbar
Lambda^-1 Jbar^T), and (I - J^T Jbar^T) H = H (I - Jbar J), so the projected torque is
beta_N H V (x_Nd' - x_N') = H V beta_N e_N': exactly IDIC's damping term of eq. (29).
What projected_osc lacks is H V (x_Nd'' - h_N), so its null error obeys
e_N'' + beta_N e_N' = x_Nd'' - h_N instead of IDIC's e_N'' + beta_N e_N' = 0: small
before contact, a jolt when the impact changes q' and with it x_Nd'' and h_N.  Like IDIC
its null motion does not feel the contact force (J_N H^-1 J^T = 0 for both).

The common null-velocity measure
--------------------------------
:func:`null_velocity_error_h` measures every law in the same, coordinate-free way:
the H-norm of the homogeneous joint velocity in the IDIC frame (W = H) against the
manipulability reference, ||q_h' - q_hd'||_H with q_h' = (I - Jbar J) q' = V x_N' and
q_hd' = kappa (I - Jbar J) H^-1 grad m = V x_Nd'.  ||v||_H = sqrt(v^T H v) is
sqrt(2 x the kinetic energy) of v, in sqrt(J): it depends neither on the choice of V
nor on the joint coordinates.  For IDIC it is sqrt(Lambda_N) |x_Nd' - x_N'| (r = 1).
"""

from __future__ import annotations

import numpy as np

from .chain_derivatives import manipulability_gradient as chain_manipulability_gradient
from .control_law import ImpedanceGains, TaskReference, Torques, extended_impedance_torque
from .decomposition import decompose
from .idic_terms import IdicTerms, idic_terms_arrays, pseudoinverse_and_manipulability
from .kinematics import jacobian_partial_derivatives
from .manipulability import manipulability, manipulability_gradient_from
from .null_reference import null_acceleration_reference, null_velocity_reference_from
from .model import ArmModel
from .terms import robot_terms

LAWS = ("idic", "identity_weighting", "projected_osc", "no_null_control")
DEFAULT_LAW = "idic"
# the joint-space metric W each law decomposes with ("inertia": W = H, "identity": W = I)
LAW_WEIGHTING = {
    "idic": "inertia",
    "identity_weighting": "identity",
    "projected_osc": "inertia",
    "no_null_control": "inertia",
}
LAW_DESCRIPTIONS = {
    "idic": "IDIC, W = H (eqs. 28-29)",
    "identity_weighting": "W = I (eq. 23, M_Ed = Lambda_E)",
    "projected_osc": "operational-space impedance + dynamically consistent null projection",
    "no_null_control": "eq. 28 with tau_N = 0",
}


def check_law(law: str) -> str:
    """``law`` if it is one of :data:`LAWS`, else ValueError naming them."""
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got '{law}'")
    return law


# ----------------------------------------------------------------------------- the pieces


def task_force(Lambda, h, x, dx, reference: TaskReference, f, gains: ImpedanceGains) -> np.ndarray:
    """F = Lambda (x_d'' - h) + B_d e' + K_d e + (1 - alpha) f: the braces of eq. (28) plus its
    force term, so that tau_P = J^T F."""
    e = reference.x - x
    de = reference.dx - dx
    return Lambda @ (reference.ddx - h) + gains.Bd @ de + gains.Kd @ e + (1.0 - gains.alpha) * f


def dynamically_consistent_inverse(J: np.ndarray, H: np.ndarray) -> np.ndarray:
    """Jbar = H^-1 J^T Lambda, Lambda = (J H^-1 J^T)^-1 (n x m): J_W^+ of eq. (7) with W = H."""
    Hinv_Jt = np.linalg.solve(H, J.T)
    return Hinv_Jt @ np.linalg.inv(J @ Hinv_Jt)


def null_torque_projector(J: np.ndarray, H: np.ndarray) -> np.ndarray:
    """N = I - J^T Jbar^T (n x n): torques N tau_0 cause no task acceleration (J H^-1 N = 0)."""
    return np.eye(J.shape[1]) - J.T @ dynamically_consistent_inverse(J, H).T


def manipulability_joint_velocity(H: np.ndarray, grad_m: np.ndarray, kappa: float) -> np.ndarray:
    """q_ref' = kappa H^-1 grad m: the joint velocity whose W = H null part is V x_Nd'."""
    return kappa * np.linalg.solve(H, grad_m)


def projected_osc_secondary_torque(H, dq, grad_m, gains: ImpedanceGains, secondary_task=True):
    """tau_0 = H beta_N (q_ref' - q') (module docstring); without the secondary task q_ref' = 0
    (the self-motion is only damped, like IDIC's x_Nd' = 0)."""
    target = manipulability_joint_velocity(H, grad_m, gains.kappa) if secondary_task else 0.0
    return gains.beta_N * (H @ (target - dq))


def projected_osc_torque(J, H, n, Lambda, h, x, dx, dq, grad_m, reference, f, gains,
                         secondary_task=True) -> Torques:
    """tau = J^T F + n + (I - J^T Jbar^T) tau_0 (module docstring).

    tau_P = J^T F is eq. (28); tau_N = (I - J^T Jbar^T) tau_0 the projected secondary torque.
    """
    tau_P = J.T @ task_force(Lambda, h, x, dx, reference, f, gains)
    tau_0 = projected_osc_secondary_torque(H, dq, grad_m, gains, secondary_task)
    tau_N = null_torque_projector(J, H) @ tau_0
    return Torques(tau=tau_P + tau_N + n, tau_P=tau_P, tau_N=tau_N, n=n)


def no_null_control_torque(J, n, Lambda, h, x, dx, reference, f, gains) -> Torques:
    """tau = tau_P + n with tau_P of eq. (28) and tau_N = 0."""
    tau_P = J.T @ task_force(Lambda, h, x, dx, reference, f, gains)
    return Torques(tau=tau_P + n, tau_P=tau_P, tau_N=np.zeros_like(tau_P), n=n)


def null_velocity_error_h(J, H, dq, grad_m, kappa, secondary_task=True) -> float:
    """||q_h' - q_hd'||_H, the common null-velocity error of the comparison (module docstring).

    q_h' - q_hd' = (I - Jbar J) (q' - kappa H^-1 grad m); without the secondary task the
    reference is 0.
    """
    target = manipulability_joint_velocity(H, grad_m, kappa) if secondary_task else 0.0
    delta = dq - target
    delta = delta - dynamically_consistent_inverse(J, H) @ (J @ delta)
    return float(np.sqrt(max(delta @ (H @ delta), 0.0)))


# ----------------------------------------------------------------------------- one tick per law
# Each returns (tau, x, x', e, e', x_N', x_Nd', V, m) like controller.idic_tick_arrays, tau
# before the torque limits.  x_N' and x_Nd' are in the law's own frame (W = I for
# identity_weighting, W = H for the others; no_null_control reports the reference it ignores).


def identity_weighting_tick(arm: ArmModel, q, dq, previous_V, f, reference, gains,
                            secondary_task=True):
    """Eq. (23) with W = I on the plain reference functions (decompose, manipulability)."""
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


def _inertia_terms(idic_terms: IdicTerms, q, dq, previous_V, gains, secondary_task):
    """The W = H terms of the tick (compiled :func:`.idic_terms.idic_terms_arrays`) and J6."""
    args = idic_terms.pinocchio_terms(q, dq, previous_V, secondary_task)
    return idic_terms_arrays(*args, float(gains.kappa), *idic_terms.options(q)), args[4]


def projected_osc_tick(idic_terms: IdicTerms, q, dq, previous_V, f, reference, gains,
                       secondary_task=True):
    """:func:`projected_osc_torque` with grad m from the serial-chain formula."""
    (x, J, H, n, Lambda, V, _dV, dx, dx_N, h, _h_N, _Lambda_N, m_value, dx_Nd, _ddx_Nd), J6 = (
        _inertia_terms(idic_terms, q, dq, previous_V, gains, secondary_task))
    J_pinv, m_chol = pseudoinverse_and_manipulability(J)
    grad_m = chain_manipulability_gradient(J6, idic_terms.axes, J_pinv, m_chol)
    tau = projected_osc_torque(J, H, n, Lambda, h, x, dx, dq, grad_m, reference, f, gains,
                               secondary_task).tau
    return tau, x, dx, reference.x - x, reference.dx - dx, dx_N, dx_Nd, V, m_value


def no_null_control_tick(idic_terms: IdicTerms, q, dq, previous_V, f, reference, gains,
                         secondary_task=True):
    """:func:`no_null_control_torque`; x_Nd' is the manipulability reference it does not follow."""
    (x, J, _H, n, Lambda, V, _dV, dx, dx_N, h, _h_N, _Lambda_N, m_value, dx_Nd, _ddx_Nd), _ = (
        _inertia_terms(idic_terms, q, dq, previous_V, gains, secondary_task))
    tau = no_null_control_torque(J, n, Lambda, h, x, dx, reference, f, gains).tau
    return tau, x, dx, reference.x - x, reference.dx - dx, dx_N, dx_Nd, V, m_value
