"""What every control law takes and gives: gains, reference, torques, and the law interface.

The laws (``idic``, ``identity_weighting``, ``projected_osc``, ``no_null_control``) are
instances of :class:`ControlLaw`; :class:`~ddarm_idic.core.controller.IdicController` calls
their :meth:`ControlLaw.tick`.  Equations (20-21, 24, 30): docs/equations.md.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..idic_terms import IdicTerms
from ..model import ArmModel

NO_ROTATION = np.eye(3)  # R and R_d of a task without orientation rows (never read)


@dataclass
class ImpedanceGains:
    """alpha, B_d, K_d (eq. 20-21, values of eq. 30) and the null-motion gains of section 5."""

    alpha: float = 0.8
    Bd: np.ndarray = None
    Kd: np.ndarray = None
    beta_N: float = 20.0
    kappa: float = 100.0

    def __post_init__(self):
        if self.Bd is None:
            self.Bd = 60.0 * np.eye(2)
        if self.Kd is None:
            self.Kd = 900.0 * np.eye(2)
        self.Bd = np.atleast_2d(np.asarray(self.Bd, dtype=float))
        self.Kd = np.atleast_2d(np.asarray(self.Kd, dtype=float))


@dataclass
class TaskReference:
    """x_d, x_d', x_d'' of the task, and the desired contact force f_d.

    ``dx``, ``ddx``: m-vectors, the task rows of the desired twist (v_d; omega_d) and of its
    rate (a_d; omega_d').  ``x``: the position rows of x_d (all m for a position task).
    ``rotation``: R_d (3 x 3, base frame), needed when the task has orientation rows.
    ``force``: f_d (m-vector, N on position rows, N m on orientation rows, base frame), the
    wrench the end-effector is to exert on the environment, in the convention of the
    measured f (eq. 3); it enters the target impedance as alpha (f - f_d) (docs/equations.md,
    "Desired contact force").  None: no force reference (f_d = 0).
    """

    x: np.ndarray
    dx: np.ndarray
    ddx: np.ndarray
    rotation: np.ndarray | None = None
    force: np.ndarray | None = None


@dataclass
class Torques:
    """tau = tau_P + tau_N + n (eq. 24)."""

    tau: np.ndarray
    tau_P: np.ndarray
    tau_N: np.ndarray
    n: np.ndarray


@dataclass(frozen=True)
class LawSetup:
    """What a law's tick reads besides the state: the arm and the controller's choices, fixed
    when the controller is made.

    ``idic_terms``: the compiled W = H workspace of the arm; ``orientation``: the task has
    orientation rows; ``paper_form``: position rows, Euclidean basis, manipulability (the
    paper's form, which some laws run through shorter entries); ``no_force``: f_d = 0 (m
    zeros) for the compiled entries when the reference has no force.
    """

    arm: ArmModel
    idic_terms: IdicTerms
    basis: str
    objective: str
    orientation: bool
    paper_form: bool
    no_force: np.ndarray


class ControlLaw(ABC):
    """One control law: its name, a one-line description, the metric W it decomposes with
    (``"inertia"``: W = H, ``"identity"``: W = I) and its tick."""

    name: str
    description: str
    weighting: str
    #: True for a law written for tasks of position rows with the manipulability objective only
    position_manipulability_only: bool = False

    def fits(self, orientation: bool, objective: str) -> bool:
        """Whether the law can run a task (with orientation rows or not) and an objective."""
        return not self.position_manipulability_only or (
            not orientation and objective == "manipulability")

    @abstractmethod
    def tick(self, setup: LawSetup, q, dq, previous_V, f, reference: TaskReference, R_d,
             gains: ImpedanceGains, secondary_task: bool):
        """One tick at (q, q') with the measured force f (task rows), R_d the desired rotation
        (a placeholder for a task without orientation rows), f_d = ``reference.force`` (None:
        zero; checked by the controller).  Returns (tau, x, x', e, e', x_N',
        x_Nd', V, m, R): tau before the torque limits, x_N' and x_Nd' in the law's own frame,
        V the null basis to transport to the next tick, R the end-effector rotation (None for
        a task without orientation rows)."""
