"""One control tick: state in, torque out (decomposition + null reference + control law).

This is the piece the ROS controller node and the ROS-free scenario runner share.
It keeps one piece of state between ticks: the previous null-space basis V, so
that V is transported continuously along the motion (see
:func:`ddarm_idic.core.decomposition.null_space_basis`).

The task is the arm's (``arm.task_axes``: position rows, orientation rows; see
:mod:`.task`); ``basis`` chooses how V is normalised (``euclidean``: V^T V = I, the
paper scenario's; ``weighted``: V^T W V = I) and ``objective`` the secondary objective
whose gradient x_Nd' climbs (:mod:`.objectives`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .control_law import (
    ImpedanceGains,
    TaskReference,
    extended_impedance_torque,
    idic_torque_arrays,
    idic_torque_from_errors,
)
from .decomposition import BASES, decompose
from .idic_terms import IdicTerms, idic_terms_arrays
from .laws import (
    DEFAULT_LAW,
    LAW_WEIGHTING,
    LAWS,  # noqa: F401  re-exported: the choices of a law parameter
    check_law,
    identity_weighting_tick,
    no_null_control_tick,
    projected_osc_tick,
)
from .manipulability import manipulability
from .null_reference import null_acceleration_reference, null_velocity_reference_from
from .model import ArmModel
from .objectives import OBJECTIVES, objective_gradient
from .small_linalg import jit
from .task import task_error
from .terms import robot_terms

WEIGHTINGS = ("inertia", "identity")
# the law a weighting selects when only the weighting is given (the W of eq. 5)
WEIGHTING_LAW = {"inertia": "idic", "identity": "identity_weighting"}
# laws written for tasks of position rows and the manipulability objective only
POSITION_MANIPULABILITY_LAWS = ("projected_osc", "no_null_control")
_NO_ROTATION = np.eye(3)  # R_d placeholder of a task without orientation rows (never read)


@jit
def idic_tick_arrays(
    M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa,
    f, x_d, dx_d, ddx_d, B_d, K_d, alpha, beta_N, R, R_d, q, basis, objective, q_lower, q_upper,
):
    """One IDIC tick on arrays: :func:`.idic_terms.idic_terms_arrays` (arguments up to kappa
    from :meth:`.idic_terms.IdicTerms.pinocchio_terms`, the options from
    :meth:`~.idic_terms.IdicTerms.options`), the task error :func:`.task.task_error` (R, R_d:
    the end-effector's and the desired rotation), then
    :func:`.control_law.idic_torque_from_errors` (eqs. 28-29), in one compiled call.

    Returns (tau, x, x', e, e', x_N', x_Nd', V, m), tau before the torque limits.
    """
    x, J, H, n_torque, Lambda, V, _dV, dx, dx_N, h, h_N, _Lambda_N, m_value, dx_Nd, ddx_Nd = (
        idic_terms_arrays(
            M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa, q, basis, objective,
            q_lower, q_upper,
        )
    )
    e = task_error(axes, p, R, x_d, R_d)
    tau, _tau_P, _tau_N = idic_torque_from_errors(
        J, H, V, Lambda, h, h_N, dx, dx_N, n_torque, e, dx_d, ddx_d, dx_Nd, ddx_Nd, f,
        B_d, K_d, alpha, beta_N,
    )
    return tau, x, dx, e, dx_d - dx, dx_N, dx_Nd, V, m_value


@jit
def idic_tick_position_arrays(
    M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa,
    f, x_d, dx_d, ddx_d, B_d, K_d, alpha, beta_N,
):
    """:func:`idic_tick_arrays` for a task of position rows only, the Euclidean basis and the
    manipulability objective (the paper's form), with fewer arguments: a compiled call costs
    ~0.1 us per array argument to dispatch, and this is the paper scenario's tick.  The
    arrays it does not read (q and the joint limits) are stood in for by ``dq``; the
    arithmetic is the same (e = x_d - x is the task error of position rows)."""
    x, J, H, n_torque, Lambda, V, _dV, dx, dx_N, h, h_N, _Lambda_N, m_value, dx_Nd, ddx_Nd = (
        idic_terms_arrays(
            M, C, nle, p, J6, J6_ahead, axes, dq, V_ref, step, secondary, kappa, dq, 0, 0, dq, dq,
        )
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
    rotation: np.ndarray | None = None  # end-effector R (3 x 3) when the task has orientation rows


class IdicController:
    """One control tick of the law ``law`` (:data:`.laws.LAWS`, see :mod:`.laws`); the default,
    ``"idic"``, is IDIC (W = H, eqs. 28-29) on its compiled path.

    ``weighting`` is the older way to choose: ``"inertia"`` (W = H) gives ``"idic"`` and
    ``"identity"`` (W = I) ``"identity_weighting"``; given with ``law`` it must be the law's
    metric (:data:`.laws.LAW_WEIGHTING`).  Both stay attributes: setting ``weighting`` to
    ``"identity"`` selects ``identity_weighting`` and setting it back to ``"inertia"``
    restores the W = H law chosen before.

    ``basis``: ``euclidean`` or ``weighted`` (V^T W V = I); ``objective``: one of
    :data:`.objectives.OBJECTIVES` (the paper's is ``manipulability``).  ``idic`` and
    ``identity_weighting`` take any task, basis and objective; ``projected_osc`` and
    ``no_null_control`` tasks of position rows with the manipulability objective.
    """

    def __init__(
        self,
        arm: ArmModel,
        gains: ImpedanceGains | None = None,
        weighting: str | None = None,
        torque_limits: np.ndarray | None = None,
        law: str | None = None,
        basis: str = "euclidean",
        objective: str = "manipulability",
    ):
        if weighting is not None and weighting not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got '{weighting}'")
        if law is None:
            law = WEIGHTING_LAW[weighting or "inertia"]
        check_law(law)
        if weighting is not None and LAW_WEIGHTING[law] != weighting:
            raise ValueError(
                f"law '{law}' uses weighting '{LAW_WEIGHTING[law]}', not '{weighting}'"
            )
        if basis not in BASES:
            raise ValueError(f"basis must be one of {BASES}, got '{basis}'")
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got '{objective}'")
        self.arm = arm
        self.basis = basis
        self.objective = objective
        self._orientation = arm.has_orientation
        self._paper_form = not self._orientation and basis == "euclidean" and objective == "manipulability"
        self._check_law_fits(law)
        self.gains = gains or ImpedanceGains()
        self._law = law
        self._inertia_law = law if LAW_WEIGHTING[law] == "inertia" else DEFAULT_LAW
        self.torque_limits = (
            np.asarray(torque_limits, dtype=float) if torque_limits is not None else arm.effort_limits
        )
        self._identity = np.eye(arm.n)
        self._zero = np.zeros((arm.n, arm.n))
        self.previous_V = None
        self._idic_terms = IdicTerms(arm, basis, objective)
        self._axes = self._idic_terms.axes

    def _check_law_fits(self, law: str):
        """ValueError when ``law`` cannot run this controller's task or objective."""
        if law in POSITION_MANIPULABILITY_LAWS and (self._orientation or self.objective != "manipulability"):
            raise ValueError(
                f"law '{law}' runs tasks of position rows with the manipulability objective only "
                f"(task rows {self.arm.task_axes.tolist()}, objective '{self.objective}')"
            )

    @property
    def law(self) -> str:
        """The control law, one of :data:`.laws.LAWS`."""
        return self._law

    @law.setter
    def law(self, value: str):
        check_law(value)
        self._check_law_fits(value)
        self._law = value
        if LAW_WEIGHTING[value] == "inertia":
            self._inertia_law = value

    @property
    def weighting(self) -> str:
        """The metric W of the law: ``"inertia"`` (W = H) or ``"identity"`` (W = I)."""
        return LAW_WEIGHTING[self._law]

    @weighting.setter
    def weighting(self, value: str):
        if value not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got '{value}'")
        if value != self.weighting:
            self.law = WEIGHTING_LAW["identity"] if value == "identity" else self._inertia_law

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
        """Torque for state (q, q'), measured contact force f (base frame, task rows).

        With ``secondary_task=False`` the null reference is x_Nd' = x_Nd'' = 0: the
        null motion is only damped (B_N = beta_N Lambda_N), as when holding a pose.
        A task with orientation rows needs ``reference.rotation`` (R_d).
        """
        arm, gains = self.arm, self.gains
        R_d = reference.rotation
        if R_d is None:
            if self._orientation:
                raise ValueError("the task has orientation rows: the reference needs a rotation")
            R_d = _NO_ROTATION
        if self._law == "idic":
            # W = H: the tuned path (same mathematics as decompose + the objectives, tested equal):
            # Pinocchio, then terms, task error and control law in one compiled call
            fast = self._idic_terms
            terms = fast.pinocchio_terms(q, dq, self.previous_V, secondary_task)
            if self._paper_form:  # the same lines through the entry with fewer arguments
                tau, x, dx, e, de, dx_N, dx_Nd, V, m_value = idic_tick_position_arrays(
                    *terms, float(gains.kappa), f, reference.x, reference.dx, reference.ddx,
                    gains.Bd, gains.Kd, float(gains.alpha), float(gains.beta_N),
                )
                self.previous_V = V
                return self._output(tau, x, dx, e, de, dx_N, dx_Nd, m_value, f)
            rotation = fast.rotation()
            tau, x, dx, e, de, dx_N, dx_Nd, V, m_value = idic_tick_arrays(
                *terms, float(gains.kappa), f, reference.x, reference.dx, reference.ddx,
                gains.Bd, gains.Kd, float(gains.alpha), float(gains.beta_N),
                rotation if self._orientation else _NO_ROTATION, R_d, *fast.options(q),
            )
            self.previous_V = V
            return self._output(
                tau, x, dx, e, de, dx_N, dx_Nd, m_value, f, rotation.copy() if self._orientation else None
            )
        if self._law == "identity_weighting" and not self._paper_form:
            return self._identity_weighting(q, dq, f, reference, R_d, secondary_task)
        if self._law == "identity_weighting":
            tick = identity_weighting_tick(
                self.arm, q, dq, self.previous_V, f, reference, gains, secondary_task)
        else:
            law_tick = projected_osc_tick if self._law == "projected_osc" else no_null_control_tick
            tick = law_tick(self._idic_terms, q, dq, self.previous_V, f, reference, gains,
                            secondary_task)
        tau, x, dx, e, de, dx_N, dx_Nd, V, m_value = tick
        self.previous_V = V
        return self._output(tau, x, dx, e, de, dx_N, dx_Nd, m_value, f)

    def _identity_weighting(self, q, dq, f, reference, R_d, secondary_task):
        """identity_weighting (eq. 23, W = I) for any task, basis and objective, on the
        reference functions."""
        arm, gains = self.arm, self.gains
        terms = robot_terms(arm, q, dq)
        x, m_value = terms.x, manipulability(terms.J)
        ets = decompose(terms, self._identity, self._zero, self.previous_V, self.basis)
        if secondary_task:
            grad = objective_gradient(self.objective, arm, q)
            dx_Nd = null_velocity_reference_from(ets.Lambda_N, ets.V, grad, gains.kappa)
            ddx_Nd = null_acceleration_reference(arm, q, dq, ets.V, gains.kappa, self.objective)
        else:
            dx_Nd = ddx_Nd = np.zeros(arm.r)
        e = task_error(self._axes, terms.p, terms.R, np.asarray(reference.x, dtype=float), R_d)
        torques = extended_impedance_torque(ets, x, reference, dx_Nd, ddx_Nd, f, gains, e=e)
        self.previous_V = ets.V
        return self._output(
            torques.tau, x, ets.dx, e, reference.dx - ets.dx, ets.dx_N, dx_Nd, m_value, f,
            terms.R if self._orientation else None,
        )

    def _output(self, tau, x, dx, e, de, dx_N, dx_Nd, m_value, f, rotation=None) -> ControlOutput:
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
            rotation=rotation,
        )
