"""One control tick: state in, torque out, through the chosen law (:mod:`.laws`), clipped to
the torque limits.

The piece the ROS controller node and the ROS-free scenario runner share.  It keeps one piece
of state between ticks: the previous null-space basis V, transported continuously along the
motion (:func:`ddarm_idic.core.decomposition.null_space_basis`).  Equations: docs/equations.md.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .decomposition import BASES
from .idic_terms import IdicTerms
from .laws import (
    DEFAULT_LAW,
    LAW_BY_NAME,
    LAW_WEIGHTING,
    LAWS,  # noqa: F401  re-exported: the choices of a law parameter
    ImpedanceGains,
    LawSetup,
    TaskReference,
    check_law,
)
from .laws.interface import NO_ROTATION
from .model import ArmModel
from .objectives import OBJECTIVES

WEIGHTINGS = ("inertia", "identity")
# the law a weighting selects when only the weighting is given (the W of eq. 5)
WEIGHTING_LAW = {"inertia": "idic", "identity": "identity_weighting"}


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
    # with a singular threshold: sigma_min(J) and the damping lambda^2 (0 outside the band)
    sigma_min: float | None = None
    damping: float = 0.0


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
    ``no_null_control`` tasks of position rows with the manipulability objective
    (:attr:`.laws.ControlLaw.position_manipulability_only`).

    Robust options (docs/equations.md; all 0 = off, the paper's tick bit for bit), attributes
    that may change between ticks: ``singular_threshold`` sigma_0 (damped Lambda and V' where
    sigma_min(J) < sigma_0, on the compiled W = H terms); ``null_ramp_time`` (s): kappa ramped
    in, C2, over that time from every tick that starts the null motion toward the objective
    (the first, after :meth:`reset`, after ticks without the secondary task), counted in
    ticks of ``control_period`` s; ``null_speed_limit`` (rad/s): the soft bound of |V x_Nd'|.
    The last two shape the x_Nd' of the compiled terms (``idic``; the W = H comparison laws
    report it), not ``projected_osc``'s or ``identity_weighting``'s own references.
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
        singular_threshold: float = 0.0,
        null_ramp_time: float = 0.0,
        null_speed_limit: float = 0.0,
        control_period: float = 0.004,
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
        self._check_law_fits(law)
        self.gains = gains or ImpedanceGains()
        self._law = law
        self._tick = LAW_BY_NAME[law].tick
        self._inertia_law = law if LAW_WEIGHTING[law] == "inertia" else DEFAULT_LAW
        self.torque_limits = (
            arm.effort_limits if torque_limits is None else np.asarray(torque_limits, dtype=float)
        )
        self.previous_V = None
        self._setup = LawSetup(
            arm=arm,
            idic_terms=IdicTerms(arm, basis, objective),
            basis=basis,
            objective=objective,
            orientation=self._orientation,
            paper_form=(not self._orientation and basis == "euclidean"
                        and objective == "manipulability"),
            no_force=np.zeros(arm.m),
        )
        self._terms = self._setup.idic_terms
        self.control_period = float(control_period)
        self.singular_threshold = singular_threshold
        self.null_speed_limit = null_speed_limit
        self.null_ramp_time = null_ramp_time
        self._null_ticks = 0  # ticks with the secondary task since it (re)started

    @property
    def singular_threshold(self) -> float:
        """sigma_0 of the singular band (0: off)."""
        return self._terms.singular_threshold

    @singular_threshold.setter
    def singular_threshold(self, value: float):
        self._terms.singular_threshold = _non_negative("singular_threshold", value)

    @property
    def null_speed_limit(self) -> float:
        """Soft limit of the null reference's joint speed |V x_Nd'| (rad/s; 0: off)."""
        return self._terms.null_speed_limit

    @null_speed_limit.setter
    def null_speed_limit(self, value: float):
        self._terms.null_speed_limit = _non_negative("null_speed_limit", value)

    @property
    def null_ramp_time(self) -> float:
        """Time (s) over which kappa is ramped in when the null motion starts (0: off)."""
        return self._null_ramp_time

    @null_ramp_time.setter
    def null_ramp_time(self, value: float):
        self._null_ramp_time = _non_negative("null_ramp_time", value)
        if self._null_ramp_time == 0.0:
            self._terms.null_scale, self._terms.null_scale_rate = 1.0, 0.0

    def _advance_null_ramp(self, secondary_task: bool):
        """rho, rho' of this tick into the terms: rho = 10u^3 - 15u^4 + 6u^5, u = k dt / T."""
        if not secondary_task:
            self._null_ticks = 0
            return
        T = self._null_ramp_time
        if T > 0.0:
            u = min(self._null_ticks * self.control_period / T, 1.0)
            self._terms.null_scale = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
            self._terms.null_scale_rate = 30.0 * u * u * (1.0 - u) * (1.0 - u) / T
        self._null_ticks += 1

    def _check_law_fits(self, law: str):
        """ValueError when ``law`` cannot run this controller's task or objective."""
        if not LAW_BY_NAME[law].fits(self._orientation, self.objective):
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
        self._tick = LAW_BY_NAME[value].tick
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
        """Forget the transported null basis (next tick starts from the default orientation) and
        start kappa's ramp again."""
        self.previous_V = None
        self._null_ticks = 0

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
        ``reference.force`` (f_d, optional): the contact force to exert, task rows like f;
        ValueError unless m finite numbers.
        """
        R_d = reference.rotation
        if R_d is None:
            if self._orientation:
                raise ValueError("the task has orientation rows: the reference needs a rotation")
            R_d = NO_ROTATION
        if reference.force is not None:
            reference = self._with_checked_force(reference)
        self._advance_null_ramp(secondary_task)
        self._terms.singular_rate = self.gains.beta_N  # the lost directions damped like x_N
        self._terms.singular_stiffness = self.gains.Kd  # and sprung with the task's stiffness
        tau, x, dx, e, de, dx_N, dx_Nd, V, m_value, rotation = self._tick(
            self._setup, q, dq, self.previous_V, f, reference, R_d, self.gains, secondary_task)
        self.previous_V = V
        return self._output(tau, x, dx, e, de, dx_N, dx_Nd, m_value, f, rotation)

    def _with_checked_force(self, reference: TaskReference) -> TaskReference:
        """``reference`` with f_d as a float array of the m task rows; ValueError when f_d is
        not m finite numbers."""
        m = self.arm.m
        try:
            f_d = np.ascontiguousarray(reference.force, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(
                f"the force reference must be {m} numbers, got {reference.force!r}") from None
        if f_d.shape != (m,):
            raise ValueError(
                f"the force reference must have {m} values (task rows "
                f"{self.arm.task_axes.tolist()}), got shape {f_d.shape}")
        if not np.all(np.isfinite(f_d)):
            raise ValueError(f"the force reference must be finite, got {f_d.tolist()}")
        if not f_d.flags.writeable:  # a read-only array is another type to the compiled tick
            f_d = f_d.copy()
        return reference if f_d is reference.force else replace(reference, force=f_d)

    def _output(self, tau, x, dx, e, de, dx_N, dx_Nd, m_value, f, rotation=None) -> ControlOutput:
        limits = self.torque_limits
        sigma_min, damping = None, 0.0
        if self._terms.singular_threshold > 0.0:
            sigma_min, damping = (float(v) for v in self._terms.diagnostics)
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
            sigma_min=sigma_min,
            damping=damping,
        )


def _non_negative(name: str, value) -> float:
    value = float(value)
    if not (np.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return value
