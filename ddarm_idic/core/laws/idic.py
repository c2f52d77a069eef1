"""The inertially decoupled impedance controller (IDIC, W = H): eqs. (24), (28), (29), with the
desired contact force f_d (+ alpha J^T f_d in tau_P).

:func:`idic_torque` is the reference on a decomposition (``ExtendedTaskSpace``);
:func:`idic_tick_arrays` the compiled tick the controller runs (the terms of
:mod:`ddarm_idic.core.idic_terms`, the task error and the law in one call).
Equations: docs/equations.md.
"""

from __future__ import annotations

import numpy as np

from ..decomposition import ExtendedTaskSpace
from ..idic_terms import idic_terms_arrays
from ..small_linalg import jit, mat_t_vec, mat_vec
from ..task import task_error
from .interface import NO_ROTATION, ControlLaw, ImpedanceGains, TaskReference, Torques


def idic_torque(
    ets: ExtendedTaskSpace,
    x: np.ndarray,
    reference: TaskReference,
    dx_Nd: np.ndarray,
    ddx_Nd: np.ndarray,
    f: np.ndarray,
    gains: ImpedanceGains,
    e: np.ndarray | None = None,
) -> Torques:
    """Inertially decoupled impedance controller (W = H), eqs. (24), (28), (29).

    tau_P = J^T {Lambda [x_d'' - h] + B_d e' + K_d e} + (1 - alpha) J^T f + alpha J^T f_d  (28)
    tau_N = H V [x_Nd'' + beta_N e_N' - h_N]                                (29)
    tau   = tau_P + tau_N + n                                               (24)

    ``ets`` must come from :func:`decompose` with W = H (then ``ets.Lambda`` is
    (J H^-1 J^T)^-1).  With B_N = beta_N Lambda_N this equals eq. (23).
    ``e``: the task error when it is not reference.x - x (orientation rows).
    f_d = ``reference.force`` (None: 0).
    """
    if e is None:
        e = reference.x - x
    f_d = np.zeros(len(f)) if reference.force is None else np.asarray(reference.force, float)
    tau, tau_P, tau_N = idic_torque_from_errors(
        ets.J, ets.H, ets.V, ets.Lambda, ets.h, ets.h_N, ets.dx, ets.dx_N, ets.n,
        e, reference.dx, reference.ddx, dx_Nd, ddx_Nd, f, f_d,
        gains.Bd, gains.Kd, float(gains.alpha), float(gains.beta_N),
    )
    return Torques(tau=tau, tau_P=tau_P, tau_N=tau_N, n=ets.n)


@jit
def idic_torque_arrays(
    J, H, V, Lambda, h, h_N, dx, dx_N, n, x, x_d, dx_d, ddx_d, dx_Nd, ddx_Nd, f, f_d, B_d, K_d,
    alpha, beta_N,
):
    """The body of :func:`idic_torque` on arrays: (tau, tau_P, tau_N) of eqs. (28), (29), (24).

    Written with the helpers of :mod:`.small_linalg` (``mat_vec(A, x)`` is A x,
    ``mat_t_vec(A, x)`` is A^T x) so that it runs compiled by numba, or as numpy without it.
    """
    return idic_torque_from_errors(
        J, H, V, Lambda, h, h_N, dx, dx_N, n, x_d - x, dx_d, ddx_d, dx_Nd, ddx_Nd, f, f_d, B_d,
        K_d, alpha, beta_N,
    )


@jit
def idic_torque_from_errors(
    J, H, V, Lambda, h, h_N, dx, dx_N, n, e, dx_d, ddx_d, dx_Nd, ddx_Nd, f, f_d, B_d, K_d, alpha,
    beta_N,
):
    """:func:`idic_torque_arrays` with the task error e given (any task, orientation rows too).
    f_d = 0 adds an exact zero last, so the torque is the one without a force reference."""
    de = dx_d - dx
    de_N = dx_Nd - dx_N
    f_P = (mat_vec(Lambda, ddx_d - h) + mat_vec(B_d, de) + mat_vec(K_d, e) + (1.0 - alpha) * f
           + alpha * f_d)
    tau_P = mat_t_vec(J, f_P)  # (28)
    tau_N = mat_vec(H, mat_vec(V, ddx_Nd + beta_N * de_N - h_N))  # (29)
    return tau_P + tau_N + n, tau_P, tau_N  # (24)


@jit
def idic_tick_arrays(
    M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa,
    f, f_d, x_d, dx_d, ddx_d, B_d, K_d, alpha, beta_N, R, R_d, q, basis, objective, q_lower,
    q_upper, singular_threshold, singular_rate, singular_stiffness, null_scale, null_scale_rate,
    null_speed_limit, diagnostics,
):
    """One IDIC tick on arrays: :func:`.idic_terms.idic_terms_arrays` (arguments up to kappa
    from :meth:`.idic_terms.IdicTerms.pinocchio_terms`, the options from
    :meth:`~.idic_terms.IdicTerms.options`), the task error :func:`.task.task_error` (R, R_d:
    the end-effector's and the desired rotation), then :func:`idic_torque_from_errors`
    (eqs. 28-29), in one compiled call.

    Returns (tau, x, x', e, e', x_N', x_Nd', V, m), tau before the torque limits.
    """
    x, J, H, n_torque, Lambda, V, _dV, dx, dx_N, h, h_N, _Lambda_N, m_value, dx_Nd, ddx_Nd = (
        idic_terms_arrays(
            M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa, q, basis,
            objective, q_lower, q_upper, singular_threshold, singular_rate, singular_stiffness,
            null_scale, null_scale_rate, null_speed_limit, diagnostics,
        )
    )
    e = task_error(axes, p, R, x_d, R_d)
    tau, _tau_P, _tau_N = idic_torque_from_errors(
        J, H, V, Lambda, h, h_N, dx, dx_N, n_torque, e, dx_d, ddx_d, dx_Nd, ddx_Nd, f, f_d,
        B_d, K_d, alpha, beta_N,
    )
    return tau, x, dx, e, dx_d - dx, dx_N, dx_Nd, V, m_value


@jit
def idic_tick_position_arrays(
    M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa,
    f, f_d, x_d, dx_d, ddx_d, B_d, K_d, alpha, beta_N,
):
    """:func:`idic_tick_arrays` for a task of position rows only, the Euclidean basis and the
    manipulability objective (the paper's form), with fewer arguments: a compiled call costs
    ~0.1 us per array argument to dispatch, and this is the paper scenario's tick.  The
    arrays it does not read (q and the joint limits) are stood in for by ``dq``; the
    arithmetic is the same (e = x_d - x is the task error of position rows).  The robust
    options are off (the diagnostics array, never written then, is stood in for by ``dq`` too)."""
    x, J, H, n_torque, Lambda, V, _dV, dx, dx_N, h, h_N, _Lambda_N, m_value, dx_Nd, ddx_Nd = (
        idic_terms_arrays(
            M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa, dq, 0, 0, dq, dq,
            0.0, 0.0, K_d, 1.0, 0.0, 0.0, dq,
        )
    )
    tau, _tau_P, _tau_N = idic_torque_arrays(
        J, H, V, Lambda, h, h_N, dx, dx_N, n_torque, x, x_d, dx_d, ddx_d, dx_Nd, ddx_Nd, f, f_d,
        B_d, K_d, alpha, beta_N,
    )
    return tau, x, dx, x_d - x, dx_d - dx, dx_N, dx_Nd, V, m_value


class Idic(ControlLaw):
    """``idic``: eqs. (28)-(29) on the compiled path, any task, basis and objective."""

    name = "idic"
    description = "IDIC, W = H (eqs. 28-29)"
    weighting = "inertia"

    def tick(self, setup, q, dq, previous_V, f, reference, R_d, gains, secondary_task):
        # Pinocchio, then terms, task error and law in one compiled call (the same
        # mathematics as decompose + the objectives, tested equal)
        fast = setup.idic_terms
        terms = fast.pinocchio_terms(q, dq, previous_V, secondary_task)
        f_d = setup.no_force if reference.force is None else reference.force
        if setup.paper_form and fast.robust_off():  # the same lines, fewer arguments
            return (*idic_tick_position_arrays(
                *terms, float(gains.kappa), f, f_d, reference.x, reference.dx, reference.ddx,
                gains.Bd, gains.Kd, float(gains.alpha), float(gains.beta_N),
            ), None)
        rotation = fast.rotation()
        return (*idic_tick_arrays(
            *terms, float(gains.kappa), f, f_d, reference.x, reference.dx, reference.ddx,
            gains.Bd, gains.Kd, float(gains.alpha), float(gains.beta_N),
            rotation if setup.orientation else NO_ROTATION, R_d, *fast.options(q),
        ), rotation.copy() if setup.orientation else None)
