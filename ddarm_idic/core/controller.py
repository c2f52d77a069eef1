"""One control tick: state in, torque out (decomposition + null reference + control law).

This is the piece the ROS controller node and the ROS-free scenario runner share.
It keeps one piece of state between ticks: the previous null-space basis V, so
that V is transported continuously along the motion (see
:func:`ddarm_idic.core.decomposition.null_space_basis`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .control_law import ImpedanceGains, TaskReference, extended_impedance_torque, idic_torque
from .decomposition import decompose
from .kinematics import jacobian_partial_derivatives
from .manipulability import (
    manipulability,
    manipulability_gradient_from,
    null_acceleration_reference,
    null_velocity_reference_from,
)
from .idic_terms import IdicTerms
from .model import ArmModel
from .terms import robot_terms

WEIGHTINGS = ("inertia", "identity")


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
            # W = H: the tuned path (same mathematics as decompose + manipulability, tested equal)
            ets, x, m_value, dx_Nd, ddx_Nd = self._idic_terms.compute(
                q, dq, self.previous_V, gains.kappa, secondary_task
            )
            torques = idic_torque(ets, x, reference, dx_Nd, ddx_Nd, f, gains)
        else:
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
        tau = np.clip(torques.tau, -self.torque_limits, self.torque_limits)
        return ControlOutput(
            tau=tau,
            tau_unclipped=torques.tau,
            x=x,
            dx=ets.dx,
            e=reference.x - x,
            de=reference.dx - ets.dx,
            dx_N=ets.dx_N,
            dx_Nd=dx_Nd,
            manipulability=m_value,
            f=f,
        )
