"""One control tick: state in, torque out (decomposition + null reference + control law).

This is the piece the ROS controller node and the ROS-free scenario runner share.
It keeps one piece of state between ticks: the previous null-space basis V, so
that V is transported continuously along the motion (see
:func:`ddarm_idic.core.decomposition.null_space_basis`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .control_law import (
    ImpedanceGains,
    TaskReference,
    extended_impedance_torque,
    idic_torque_arrays,
)
from .decomposition import decompose
from .kinematics import jacobian_partial_derivatives
from .manipulability import (
    manipulability,
    manipulability_gradient_from,
    null_acceleration_reference,
    null_velocity_reference_from,
)
from .idic_terms import IdicTerms, idic_terms_arrays
from .model import ArmModel
from .small_linalg import jit
from .terms import robot_terms

WEIGHTINGS = ("inertia", "identity")


@jit
def idic_tick_arrays(
    M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa,
    f, x_d, dx_d, ddx_d, B_d, K_d, alpha, beta_N,
):
    """One IDIC tick on arrays: :func:`.idic_terms.idic_terms_arrays` (arguments up to kappa,
    from :meth:`.idic_terms.IdicTerms.pinocchio_terms`) then
    :func:`.control_law.idic_torque_arrays` (eqs. 28-29), in one compiled call.

    Returns (tau, x, x', e, e', x_N', x_Nd', V, m), tau before the torque limits.
    """
    x, J, H, n_torque, Lambda, V, _dV, dx, dx_N, h, h_N, _Lambda_N, m_value, dx_Nd, ddx_Nd = (
        idic_terms_arrays(M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa)
    )
    tau, _tau_P, _tau_N = idic_torque_arrays(
        J, H, V, Lambda, h, h_N, dx, dx_N, n_torque, x, x_d, dx_d, ddx_d, dx_Nd, ddx_Nd, f,
        B_d, K_d, alpha, beta_N,
    )
    return tau, x, dx, x_d - x, dx_d - dx, dx_N, dx_Nd, V, m_value


@dataclass
class ControlOutput:
    """What one tick computed; ``tau`` is clipped to the torque limits."""

    tau: np.ndarray
    tau_unclipped: np.ndarray
    x: np.ndarray
    dx: np.ndarray
    e: np.ndarray
    de: np.ndarray
    dx_N: np.ndarray
    dx_Nd: np.ndarray
    manipulability: float
    f: np.ndarray


class IdicController:
    """Extended impedance controller; ``weighting='inertia'`` (W = H) is IDIC (eqs. 28-29)."""

    def __init__(
        self,
        arm: ArmModel,
        gains: ImpedanceGains | None = None,
        weighting: str = "inertia",
        torque_limits: np.ndarray | None = None,
    ):
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got '{weighting}'")
        self.arm = arm
        self.gains = gains or ImpedanceGains()
        self.weighting = weighting
        self.torque_limits = (
            np.asarray(torque_limits, dtype=float) if torque_limits is not None else arm.effort_limits
        )
        self._identity = np.eye(arm.n)
        self._zero = np.zeros((arm.n, arm.n))
        self.previous_V = None
        self._idic_terms = IdicTerms(arm)

    def reset(self):
        """Forget the transported null basis (next tick starts from the default orientation)."""
        self.previous_V = None

    def compute(
        self,
        q: np.ndarray,
        dq: np.ndarray,
        f: np.ndarray,
        reference: TaskReference,
        secondary_task: bool = True,
    ) -> ControlOutput:
        """Torque for state (q, q'), measured contact force f (base frame, task axes).

        With ``secondary_task=False`` the null reference is x_Nd' = x_Nd'' = 0: the
        null motion is only damped (B_N = beta_N Lambda_N), as when holding a pose.
        """
        arm, gains = self.arm, self.gains
        if self.weighting == "inertia":
            # W = H: the tuned path (same mathematics as decompose + manipulability, tested equal):
            # Pinocchio, then terms and control law in one compiled call
            tau, x, dx, e, de, dx_N, dx_Nd, V, m_value = idic_tick_arrays(
                *self._idic_terms.pinocchio_terms(q, dq, self.previous_V, secondary_task),
                float(gains.kappa), f, reference.x, reference.dx, reference.ddx,
                gains.Bd, gains.Kd, float(gains.alpha), float(gains.beta_N),
            )
            self.previous_V = V
            return self._output(tau, x, dx, e, de, dx_N, dx_Nd, m_value, f)
        terms = robot_terms(arm, q, dq)
        x, m_value = terms.x, manipulability(terms.J)
        ets = decompose(terms, self._identity, self._zero, self.previous_V)
        if secondary_task:
            grad_m = manipulability_gradient_from(terms.J, jacobian_partial_derivatives(arm, q))
            dx_Nd = null_velocity_reference_from(ets.Lambda_N, ets.V, grad_m, gains.kappa)
            ddx_Nd = null_acceleration_reference(arm, q, dq, ets.V, gains.kappa)
        else:
            dx_Nd = ddx_Nd = np.zeros(arm.r)
        torques = extended_impedance_torque(ets, x, reference, dx_Nd, ddx_Nd, f, gains)
        self.previous_V = ets.V
        return self._output(
            torques.tau, x, ets.dx, reference.x - x, reference.dx - ets.dx, ets.dx_N, dx_Nd, m_value, f
        )

    def _output(self, tau, x, dx, e, de, dx_N, dx_Nd, m_value, f) -> ControlOutput:
        limits = self.torque_limits
        return ControlOutput(
            tau=np.minimum(np.maximum(tau, -limits), limits),  # np.clip, at a third of its cost
            tau_unclipped=tau,
            x=x,
            dx=dx,
            e=e,
            de=de,
            dx_N=dx_N,
            dx_Nd=dx_Nd,
            manipulability=m_value,
            f=f,
        )
