"""The IDIC quantities of one tick (W = H), computed with as few calls as possible.

Same mathematics as :func:`ddarm_idic.core.decomposition.decompose` plus the null
references of :mod:`ddarm_idic.core.manipulability`, arranged for speed at 250 Hz:
one Pinocchio pass for H, n, J, x; one for J'; one for H' (Coriolis); H^-1 from
Pinocchio; dJ/dq_i from J' along unit velocities; small dense products only.
The tests check it against the reference functions.

With W = H (eq. 25):
    Lambda   = (J H^-1 J^T)^-1
    V        = P V_prev (V_prev^T P V_prev)^-1/2,  P = I - J^+ J      (transported basis)
    V'       = -J^+ J' V
    Lambda_N = V^T H V,   x_N' = Lambda_N^-1 V^T H q'                 (eq. 10)
    h_N      = Lambda_N^-1 [(V'^T H + V^T H') q' - Lambda_N' x_N']    (J_N' q', eq. 19)
    Lambda_N'= V'^T H V + V^T H' V + V^T H V'
    g        = grad m,  g_i = m tr(dJ/dq_i J^+)
    x_Nd'    = kappa Lambda_N^-1 V^T g                                (section 5)
    x_Nd''   = kappa Lambda_N^-1 [V'^T g + V^T g' - Lambda_N' x_Nd'/kappa]
    g'       = (grad m(q + s q') - grad m(q)) / s,  |s q'| = GRADIENT_STEP   (forward difference)
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .decomposition import ExtendedTaskSpace, generalized_cross_product
from .kinematics import LWA
from .model import ArmModel

GRADIENT_STEP = 1e-6  # rad: |s q'| of the forward difference for d/dt grad m


class IdicTerms:
    """Workspace for the per-tick IDIC terms of one arm (not thread-safe: one per controller)."""

    def __init__(self, arm: ArmModel):
        self.arm = arm
        self.model = arm.model
        self.data = arm.model.createData()
        self.fid = arm.ee_frame_id
        self.axes = arm.task_axes
        n = arm.n
        self._units = np.eye(n)
        self._dJ_dq = np.empty((n, arm.m, n))

    def _jacobian_partials(self, q):
        """dJ/dq_i (n, m, n): J' along the unit velocity e_i."""
        model, data, fid, axes, out = self.model, self.data, self.fid, self.axes, self._dJ_dq
        for i in range(model.nv):
            pin.computeJointJacobiansTimeVariation(model, data, q, self._units[i])
            out[i] = pin.getFrameJacobianTimeVariation(model, data, fid, LWA)[axes, :]
        return out

    def _gradient(self, J, J_pinv, dJ_dq):
        """grad m and m: g_i = m tr(dJ/dq_i J^+) (d det A = det A tr(A^-1 dA), A = J J^T)."""
        m_value = np.sqrt(max(np.linalg.det(J @ J.T), 0.0))
        n = J.shape[1]
        return m_value * (dJ_dq.reshape(n, -1) @ J_pinv.T.reshape(-1)), m_value

    def compute(self, q, dq, previous_V, kappa, secondary_task=True):
        """(ets, x, manipulability, x_Nd', x_Nd'') at (q, q').

        ``ets`` holds the fields :func:`ddarm_idic.core.control_law.idic_torque` reads.
        """
        model, data, fid, axes = self.model, self.data, self.fid, self.axes
        pin.computeAllTerms(model, data, q, dq)
        H = np.triu(data.M) + np.triu(data.M, 1).T
        n_torque = data.nle.copy()
        pin.updateFramePlacement(model, data, fid)
        x = data.oMf[fid].translation[axes]
        J = pin.getFrameJacobian(model, data, fid, LWA)[axes, :]
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        dJ = pin.getFrameJacobianTimeVariation(model, data, fid, LWA)[axes, :]
        C = pin.computeCoriolisMatrix(model, data, q, dq)
        dH = C + C.T
        H_inv = pin.computeMinverse(model, data, q)
        H_inv = np.triu(H_inv) + np.triu(H_inv, 1).T

        Lambda = np.linalg.inv(J @ H_inv @ J.T)
        J_pinv = J.T @ np.linalg.inv(J @ J.T)
        if previous_V is None:
            r = J.shape[1] - J.shape[0]
            reference = (
                generalized_cross_product(J)[:, None] if r == 1 else np.eye(J.shape[1])[:, -r:]
            )
        else:
            reference = previous_V
        PV = reference - J_pinv @ (J @ reference)
        # orthonormalise: PV (PV^T PV)^-1/2 (closest orthonormal basis of N(J))
        w, U = np.linalg.eigh(PV.T @ PV)
        V = PV @ (U / np.sqrt(w)) @ U.T
        dV = -J_pinv @ (dJ @ V)
        HV = H @ V
        Lambda_N = V.T @ HV
        Lambda_N_inv = np.linalg.inv(Lambda_N)
        dx_N = Lambda_N_inv @ (HV.T @ dq)
        cross = dV.T @ HV
        dLambda_N = cross + cross.T + V.T @ dH @ V
        h_N = Lambda_N_inv @ (dV.T @ (H @ dq) + V.T @ (dH @ dq) - dLambda_N @ dx_N)

        dJ_dq = self._jacobian_partials(q)
        g, m_value = self._gradient(J, J_pinv, dJ_dq)
        if secondary_task:
            dx_Nd = kappa * (Lambda_N_inv @ (V.T @ g))
            speed = np.sqrt(dq @ dq)
            if speed > 1e-12:
                s = GRADIENT_STEP / speed
                q_ahead = q + s * dq
                J_ahead = pin.computeFrameJacobian(model, data, q_ahead, fid, LWA)[axes, :]
                J_ahead_pinv = J_ahead.T @ np.linalg.inv(J_ahead @ J_ahead.T)
                g_ahead, _ = self._gradient(J_ahead, J_ahead_pinv, self._jacobian_partials(q_ahead))
                dg = (g_ahead - g) / s
            else:
                dg = np.zeros_like(g)
            ddx_Nd = kappa * (
                Lambda_N_inv @ (dV.T @ g + V.T @ dg - dLambda_N @ (dx_Nd / kappa))
            )
        else:
            dx_Nd = ddx_Nd = np.zeros(V.shape[1])

        ets = ExtendedTaskSpace(
            J=J, V=V, dV=dV, dx=J @ dq, dx_N=dx_N, h=dJ @ dq, h_N=h_N, H=H, n=n_torque,
            Lambda=Lambda, Lambda_N=Lambda_N, W=H,
        )
        return ets, x, m_value, dx_Nd, ddx_Nd
