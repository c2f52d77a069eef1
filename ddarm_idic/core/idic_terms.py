"""The IDIC quantities of one tick (W = H), computed with as few calls as possible.

Same mathematics as :func:`ddarm_idic.core.decomposition.decompose` plus the null
references of :mod:`ddarm_idic.core.null_reference`, arranged for speed at 250 Hz:
one Pinocchio pass for H, n, x and the 6 x n frame Jacobian J6; one for the Coriolis
matrix (H'); J' and dJ/dq_i from J6 by the serial-chain formulas of
:mod:`ddarm_idic.core.chain_derivatives`; one frame Jacobian at q + s q' for g'.
The tests check it against the reference functions.

With W = H (eq. 25):
    Lambda   = (J H^-1 J^T)^-1
    V        = P V_prev (V_prev^T P V_prev)^-1/2,  P = I - J^+ J      (transported basis)
    V'       = -J^+ J' V
  or, with the basis orthonormal in H (``basis="weighted"``, V^T H V = I):
    V        = P_H V_prev (V_prev^T P_H^T H P_H V_prev)^-1/2,  P_H = I - J_H^+ J,
               J_H^+ = H^-1 J^T Lambda
    V'       = -J_H^+ J' V - (1/2) V V^T H' V
    Lambda_N = V^T H V,   x_N' = Lambda_N^-1 V^T H q'                 (eq. 10)
    h_N      = Lambda_N^-1 [(V'^T H + V^T H') q' - Lambda_N' x_N']    (J_N' q', eq. 19)
    Lambda_N'= V'^T H V + V^T H' V + V^T H V'
    g        = grad m,  g_i = m tr(dJ/dq_i J^+)
    x_Nd'    = kappa Lambda_N^-1 V^T g                                (section 5)
    x_Nd''   = kappa Lambda_N^-1 [V'^T g + V^T g' - Lambda_N' x_Nd'/kappa]
    g'       = (grad m(q + s q') - grad m(q)) / s,  |s q'| = GRADIENT_STEP   (forward difference)
  (g = grad p of a joint objective and its exact rate g' for ``objective`` joint_centre or
  joint_limits, :mod:`ddarm_idic.core.objectives`).
The task rows may include orientation rows (J' from the chain formulas for omega).

The lines are written once, in :func:`idic_terms_arrays`, with the helpers of
:mod:`ddarm_idic.core.small_linalg`: compiled by numba when it is importable (and not
disabled with ``DDARM_IDIC_NO_JIT=1``), else numpy.  The controller runs it and the
control law in one compiled call (:func:`ddarm_idic.core.laws.idic.idic_tick_arrays`).
A J J^T, H or Lambda_N that is not positive definite (a singular arm) raises
``numpy.linalg.LinAlgError``.  The robust options (a singular band, kappa's ramp, a soft limit
of the null reference's speed; all off by default, then bit for bit the lines above) are
derived in docs/equations.md.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .chain_derivatives import (
    manipulability_gradient,
    supports_chain_formula,
    task_jacobian_partials,
    task_jacobian_rate,
)
from .decomposition import BASES, ExtendedTaskSpace, generalized_cross_product, null_space_basis
from .kinematics import LWA
from .model import ArmModel
from .objectives import joint_objective_terms, objective_code
from .small_linalg import (
    cholesky,
    cholesky_inverse,
    jit,
    lower_solve,
    lower_t_solve,
    mat_mul,
    mat_t_mul,
    mat_t_vec,
    mat_vec,
    orthonormal_polar,
    plus_transpose,
    spd_inverse,
    symmetric_eigen,
    weighted_orthonormal_polar,
)

GRADIENT_STEP = 1e-6  # rad: |s q'| of the forward difference for d/dt grad m


def initial_null_reference(J: np.ndarray, metric: np.ndarray | None = None) -> np.ndarray:
    """The reference transported into the first V: the generalized cross product for r = 1;
    for r > 1 the first V of :func:`.decomposition.null_space_basis` itself (the basis closest
    to the last r joints' columns, by SVD: the projected columns can be nearly dependent,
    which the compiled polar factor would not survive)."""
    m, n = J.shape
    r = n - m
    if r == 1:
        return np.ascontiguousarray(generalized_cross_product(J)[:, None])
    return np.ascontiguousarray(null_space_basis(J, None, metric))


@jit
def pseudoinverse_and_manipulability(J):
    """(J^+, m): J^+ = J^T (J J^T)^-1 and m = sqrt(det(J J^T)) = prod diag(L), J J^T = L L^T."""
    L = cholesky(mat_mul(J, J.T))
    m_value = 1.0
    for k in range(L.shape[0]):
        m_value *= L[k, k]
    return mat_mul(J.T, cholesky_inverse(L)), m_value


@jit
def position_part(p, axes):
    """x: p[axes[a]] for the position rows of the task (the first rows, see :mod:`.task`)."""
    count = 0
    for a in range(axes.shape[0]):
        if axes[a] < 3:
            count += 1
    x = np.empty(count)
    for a in range(count):
        x[a] = p[axes[a]]
    return x


@jit
def smallest_singular_value(J):
    """(sigma_min(J), u): sqrt of the smallest eigenvalue of J J^T (Jacobi rotations, m x m)
    and its unit eigenvector u (the task direction J loses first)."""
    w, U = symmetric_eigen(mat_mul(J, J.T))
    k_min = 0
    for k in range(1, w.shape[0]):
        if w[k] < w[k_min]:
            k_min = k
    return math.sqrt(max(w[k_min], 0.0)), U[:, k_min].copy()


@jit
def singular_damping(sigma_min, threshold):
    """lambda^2 = threshold^2 (1 - (sigma_min / threshold)^2)^2 inside the band sigma_min <
    threshold, else 0: zero with zero slope at the band's edge, threshold^2 at sigma_min = 0."""
    if not sigma_min < threshold:
        return 0.0
    ratio = sigma_min / threshold
    return (threshold * (1.0 - ratio * ratio)) ** 2


@jit
def damped_pseudoinverse(J, damping):
    """J^T (J J^T + lambda^2 I)^-1 (damped least squares), lambda^2 = ``damping``."""
    JJt = mat_mul(J, J.T)
    for k in range(JJt.shape[0]):
        JJt[k, k] += damping
    return mat_mul(J.T, spd_inverse(JJt))


@jit
def ramped_null_reference(Lambda_N_inv, V, dV, dLambda_N, g, dg, kappa, kappa_rate):
    """(x_Nd', x_Nd'') = (kappa u, kappa u' + kappa' u), u = Lambda_N^-1 V^T g, for a kappa that
    changes at the rate kappa' (a ramp, the singular band's fade) or is 0."""
    u = mat_vec(Lambda_N_inv, mat_t_vec(V, g))
    du = mat_vec(Lambda_N_inv, mat_t_vec(dV, g) + mat_t_vec(V, dg) - mat_vec(dLambda_N, u))
    return kappa * u, kappa * du + kappa_rate * u


@jit
def limited_null_speed(V, dV, dx_Nd, ddx_Nd, speed_limit):
    """x_Nd' with its joint speed s = |V x_Nd'| softly limited to ``speed_limit``, and x_Nd''
    to match: x_Nd' -> c x_Nd', c = psi(s) / s, psi(s) = s up to s_k = speed_limit / 2, then
    s_k + (speed_limit - s_k) tanh((s - s_k) / (speed_limit - s_k)) (C2 at s_k, < speed_limit);
    x_Nd'' -> c x_Nd'' + c' x_Nd', c' = (psi'(s) - c) s' / s, s' = w^T w' / s, w = V x_Nd'
    (docs/equations.md, "Start from wherever the arm is").  Unchanged below s_k."""
    w = mat_vec(V, dx_Nd)
    s = math.sqrt(np.sum(w * w))
    knee = 0.5 * speed_limit
    if not s > knee:
        return dx_Nd, ddx_Nd
    span = speed_limit - knee
    dw = mat_vec(dV, dx_Nd) + mat_vec(V, ddx_Nd)
    ds = np.sum(w * dw) / s
    th = math.tanh((s - knee) / span)
    c = (knee + span * th) / s
    dc = (1.0 - th * th - c) * ds / s
    return c * dx_Nd, c * ddx_Nd + dc * dx_Nd


@jit
def idic_terms_arrays(
    M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa, q, basis, objective,
    q_lower, q_upper, singular_threshold, singular_rate, singular_stiffness, null_scale,
    null_scale_rate, null_speed_limit, diagnostics,
):
    """The module docstring's lines, from Pinocchio's outputs.

    M: H (Pinocchio 4 fills both triangles of data.M; a test pins it); C: the Coriolis
    matrix (H' = C + C^T); nle: n; p: the end-effector position (3); J6, J6_ahead: the 6 x n
    LOCAL_WORLD_ALIGNED frame Jacobians at q and at q + step q'; axes: the task rows (int
    array); V_ref: the basis to transport (n x r); then (:meth:`IdicTerms.options`) q;
    basis: 0 Euclidean-orthonormal V, 1 H-orthonormal V; objective: 0 manipulability,
    1 joint_centre, 2 joint_limits (limits q_lower, q_upper).  With ``secondary`` False,
    x_Nd' = x_Nd'' = 0; with step = 0 (arm at rest) the manipulability g' = 0.
    Robust options (:attr:`IdicTerms.singular_threshold` ..., docs/equations.md), all off with
    (0, 1, 0, 0): ``singular_threshold`` sigma_0 > 0: sigma_min(J) and the damping lambda^2 go
    into ``diagnostics`` (2 floats) and inside the band the law's Lambda and the inverse in V'
    are damped; ``null_scale``, ``null_scale_rate``: the ramp rho, rho' (1/s) of kappa;
    ``null_speed_limit``: the soft limit of |V x_Nd'| (rad/s).
    Returns (x, J, H, n, Lambda, V, V', x', x_N', h, h_N, Lambda_N, m, x_Nd', x_Nd'') with x
    the position rows of the task.
    """
    H = M.copy()
    dH = plus_transpose(C)
    n_torque = nle.copy()
    x = position_part(p, axes)
    J = J6[axes, :]
    dJ = task_jacobian_rate(J6, dq, axes)
    # Lambda = (J H^-1 J^T)^-1 = (Y^T Y)^-1 with H = L L^T, L Y = J^T
    L = cholesky(H)
    Y = lower_solve(L, J.T)
    A = mat_t_mul(Y, Y)  # J H^-1 J^T
    Lambda = spd_inverse(A)
    J_pinv, m_value = pseudoinverse_and_manipulability(J)
    # near a singularity (sigma_min(J) < sigma_0): the law's Lambda and the inverse in V' damped;
    # the projector onto N(J) stays exact (J V = 0)
    Lambda_law = Lambda
    damping = 0.0
    band = 0.0  # w = (1 - (sigma_min / sigma_0)^2)^2 in the band (1 at sigma_min = 0), else 0
    band_rate = 0.0
    if singular_threshold > 0.0:
        sigma_min, u_min = smallest_singular_value(J)
        damping = singular_damping(sigma_min, singular_threshold)
        diagnostics[0] = sigma_min
        diagnostics[1] = damping
        if damping > 0.0:
            s0_2 = singular_threshold * singular_threshold
            band = damping / s0_2
            # w' = -4 (1 - r^2) r r', r r' = sigma sigma' / sigma_0^2 = u^T J' J^T u / sigma_0^2
            rr = np.sum(u_min * mat_vec(dJ, mat_t_vec(J, u_min))) / s0_2
            band_rate = -4.0 * (1.0 - sigma_min * sigma_min / s0_2) * rr
            A_damped = A.copy()
            mu = damping * H.shape[0] / np.trace(H)  # lambda^2 / h, h = tr(H) / n
            for k in range(A.shape[0]):
                A_damped[k, k] += mu
            Lambda_law = spd_inverse(A_damped)
            J_damped = damped_pseudoinverse(J, damping)
            # Q = J^+ J - J_d^+ J = sum lambda^2 / (sigma_k^2 + lambda^2) v_k v_k^T: the joint
            # directions the task is losing; damped at the null rate, -beta Q H Q q'
            Q = mat_mul(J_pinv, J) - mat_mul(J_damped, J)
            n_torque -= singular_rate * mat_vec(Q, mat_vec(H, mat_vec(Q, dq)))
            # and a spring on sigma_min toward sigma_0, k (sigma_0 - sigma) grad sigma, k = u^T K u:
            # d sigma / d q_i = u^T (dJ/dq_i) v, v = J^T u / sigma (J v = sigma u)
            if sigma_min > 0.0:  # (0 only where the exact inverses fail first)
                v_min = mat_t_vec(J, u_min) / sigma_min
                partials = task_jacobian_partials(J6, axes)
                k_band = np.sum(u_min * mat_vec(singular_stiffness, u_min))
                push = k_band * (singular_threshold - sigma_min)
                for i in range(H.shape[0]):
                    n_torque[i] += push * np.sum(u_min * mat_vec(partials[i], v_min))
    if basis == 0:
        PV = V_ref - mat_mul(J_pinv, mat_mul(J, V_ref))
        V = orthonormal_polar(PV)  # PV (PV^T PV)^-1/2, the closest orthonormal basis of N(J)
        J_rate = J_pinv if damping == 0.0 else J_damped
        dV = -mat_mul(J_rate, mat_mul(dJ, V))
    else:
        J_H_pinv = lower_t_solve(L, mat_mul(Y, Lambda))  # H^-1 J^T Lambda = L^-T Y Lambda
        PV = V_ref - mat_mul(J_H_pinv, mat_mul(J, V_ref))
        V = weighted_orthonormal_polar(PV, H)  # the H-closest H-orthonormal basis of N(J)
        if damping > 0.0:
            J_H_pinv = lower_t_solve(L, mat_mul(Y, Lambda_law))
        dV = -mat_mul(J_H_pinv, mat_mul(dJ, V)) - 0.5 * mat_mul(V, mat_t_mul(V, mat_mul(dH, V)))
    HV = mat_mul(H, V)
    Lambda_N = mat_t_mul(V, HV)
    Lambda_N_inv = spd_inverse(Lambda_N)
    dx_N = mat_vec(Lambda_N_inv, mat_t_vec(HV, dq))
    dLambda_N = plus_transpose(mat_t_mul(dV, HV)) + mat_t_mul(V, mat_mul(dH, V))
    h_N = mat_vec(
        Lambda_N_inv,
        mat_t_vec(dV, mat_vec(H, dq)) + mat_t_vec(V, mat_vec(dH, dq)) - mat_vec(dLambda_N, dx_N),
    )
    if secondary:
        if objective == 0:
            g = manipulability_gradient(J6, axes, J_pinv, m_value)
            if step > 0.0:
                J_ahead_pinv, m_ahead = pseudoinverse_and_manipulability(J6_ahead[axes, :])
                dg = (manipulability_gradient(J6_ahead, axes, J_ahead_pinv, m_ahead) - g) / step
            else:
                dg = np.zeros_like(g)
        else:
            _value, g, dg = joint_objective_terms(objective, q, dq, q_lower, q_upper)
        # in the singular band the reference fades with (1 - w)^3 (gone at sigma_min = 0)
        fade = (1.0 - band) ** 3
        scale = null_scale * fade
        scale_rate = null_scale_rate * fade - null_scale * 3.0 * (1.0 - band) ** 2 * band_rate
        if kappa != 0.0 and scale == 1.0 and scale_rate == 0.0:
            dx_Nd = kappa * mat_vec(Lambda_N_inv, mat_t_vec(V, g))
            ddx_Nd = kappa * mat_vec(
                Lambda_N_inv,
                mat_t_vec(dV, g) + mat_t_vec(V, dg) - mat_vec(dLambda_N, dx_Nd / kappa),
            )
        else:  # kappa ramped, faded or 0 (no division by it)
            dx_Nd, ddx_Nd = ramped_null_reference(
                Lambda_N_inv, V, dV, dLambda_N, g, dg, kappa * scale, kappa * scale_rate)
        if null_speed_limit > 0.0:
            dx_Nd, ddx_Nd = limited_null_speed(V, dV, dx_Nd, ddx_Nd, null_speed_limit)
    else:
        dx_Nd = np.zeros(V.shape[1])
        ddx_Nd = np.zeros(V.shape[1])
    return (
        x, J, H, n_torque, Lambda_law, V, dV, mat_vec(J, dq), dx_N, mat_vec(dJ, dq), h_N,
        Lambda_N, m_value, dx_Nd, ddx_Nd,
    )


class IdicTerms:
    """Workspace for the per-tick IDIC terms of one arm (not thread-safe: one per controller).

    ``basis``: ``euclidean`` (V^T V = I, the paper scenario's) or ``weighted`` (V^T H V = I);
    ``objective``: the secondary objective of :mod:`ddarm_idic.core.objectives`.
    """

    def __init__(self, arm: ArmModel, basis: str = "euclidean", objective: str = "manipulability"):
        if basis not in BASES:
            raise ValueError(f"basis must be one of {BASES}, got '{basis}'")
        if not supports_chain_formula(arm.model):
            raise ValueError(
                "IdicTerms needs a serial chain of 1-DoF revolute/prismatic/helical joints "
                f"(joints: {[j.shortname() for j in arm.model.joints[1:]]})"
            )
        self.arm = arm
        self.model = arm.model
        self.data = arm.model.createData()
        # J6 at q + s q' goes into its own data, so data's M, nle, oMf stay those of q
        self.data_ahead = arm.model.createData()
        self.fid = arm.ee_frame_id
        self.axes = np.ascontiguousarray(arm.task_axes, dtype=np.int64)
        self.basis = basis
        self.objective = objective
        self._basis_code = BASES.index(basis)
        self._objective_code = objective_code(objective)
        self._lower = np.ascontiguousarray(arm.lower_limits)
        self._upper = np.ascontiguousarray(arm.upper_limits)
        # robust options (docs/equations.md), off by default: sigma_0 of the singular band;
        # kappa's ramp rho and its rate rho' (1/s); the null reference's joint speed limit
        self.singular_threshold = 0.0
        self.singular_rate = 20.0  # 1/s: the damping rate of the lost joint directions (beta_N)
        self.singular_stiffness = np.eye(arm.m)  # K of the spring on sigma_min (K_d)
        self.null_scale = 1.0
        self.null_scale_rate = 0.0
        self.null_speed_limit = 0.0
        self.diagnostics = np.zeros(2)  # sigma_min(J), lambda^2 of the last tick (threshold > 0)

    def robust_off(self) -> bool:
        """True when none of the robust options is on (the paper's tick)."""
        return (self.singular_threshold == 0.0 and self.null_scale == 1.0
                and self.null_scale_rate == 0.0 and self.null_speed_limit == 0.0)

    def pinocchio_terms(self, q, dq, previous_V, secondary_task=True):
        """Pinocchio's part of a tick: the arguments of :func:`idic_terms_arrays` up to kappa
        (kappa and :meth:`options` follow).

        Four Pinocchio calls at q (all terms, frame placement and Jacobian, Coriolis) and,
        for the manipulability g', a frame Jacobian at q + s q' in a second data.  M, nle and
        p are views into this workspace's data (as is :meth:`rotation`): use them before the
        next call.
        """
        model, data, fid = self.model, self.data, self.fid
        pin.computeAllTerms(model, data, q, dq)  # kinematics, joint Jacobians, H (CRBA), n (NLE)
        pin.updateFramePlacement(model, data, fid)
        J6 = pin.getFrameJacobian(model, data, fid, LWA)
        C = pin.computeCoriolisMatrix(model, data, q, dq)
        if previous_V is None:
            V_ref = initial_null_reference(J6[self.axes], data.M if self._basis_code == 1 else None)
        else:
            V_ref = previous_V
        step, J6_ahead = 0.0, J6
        if secondary_task and self._objective_code == 0:
            speed = math.sqrt(dq @ dq)
            if speed > 1e-12:
                step = GRADIENT_STEP / speed
                J6_ahead = pin.computeFrameJacobian(model, self.data_ahead, q + step * dq, fid, LWA)
        return (
            data.M, C, data.nle, data.oMf[fid].translation, J6, J6_ahead, self.axes, dq, V_ref,
            step, bool(secondary_task),
        )

    def options(self, q):
        """The arguments of :func:`idic_terms_arrays` after kappa: (q, basis, objective, limits,
        then the robust options and the diagnostics array)."""
        return (q, self._basis_code, self._objective_code, self._lower, self._upper,
                float(self.singular_threshold), float(self.singular_rate),
                self.singular_stiffness, float(self.null_scale),
                float(self.null_scale_rate), float(self.null_speed_limit), self.diagnostics)

    def rotation(self):
        """R of the end-effector at the last :meth:`pinocchio_terms` (a view into the data)."""
        return self.data.oMf[self.fid].rotation

    def compute(self, q, dq, previous_V, kappa, secondary_task=True):
        """(ets, x, manipulability, x_Nd', x_Nd'') at (q, q').

        ``ets`` holds the fields :func:`ddarm_idic.core.laws.idic.idic_torque` reads.
        """
        x, J, H, n_torque, Lambda, V, dV, dx, dx_N, h, h_N, Lambda_N, m_value, dx_Nd, ddx_Nd = (
            idic_terms_arrays(
                *self.pinocchio_terms(q, dq, previous_V, secondary_task), float(kappa),
                *self.options(q),
            )
        )
        ets = ExtendedTaskSpace(
            J=J, V=V, dV=dV, dx=dx, dx_N=dx_N, h=h, h_N=h_N, H=H, n=n_torque,
            Lambda=Lambda, Lambda_N=Lambda_N, W=H,
        )
        return ets, x, m_value, dx_Nd, ddx_Nd
