"""Secondary objectives p(q) whose gradient the null motion climbs (paper section 5,
generalised), one file each, and their registry:

    x_Nd'  = kappa Lambda_N^-1 V^T grad p(q)
    x_Nd'' = kappa Lambda_N^-1 [V'^T g + V^T g' - Lambda_N' x_Nd' / kappa],  g' = (d grad p/dq) q'

``manipulability`` (the paper's, :mod:`.manipulability`), ``joint_centre``
(:mod:`.joint_centre`), ``joint_limits`` (:mod:`.joint_limits`).  docs/equations.md.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import jacobian
from ..small_linalg import jit
from .joint_centre import joint_centre_terms
from .joint_limits import LIMIT_MARGIN, joint_limits_terms

# aliased: the package's name ``manipulability`` stays the module
from .manipulability import manipulability as _manipulability
from .manipulability import manipulability_gradient as _manipulability_gradient

OBJECTIVES = ("manipulability", "joint_centre", "joint_limits")
OBJECTIVE_CODES = {name: code for code, name in enumerate(OBJECTIVES)}


def objective_code(name: str) -> int:
    """The integer the compiled tick uses for objective ``name``; ValueError if unknown."""
    if name not in OBJECTIVE_CODES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got '{name}'")
    return OBJECTIVE_CODES[name]


@jit
def joint_objective_terms(code, q, dq, lower, upper):
    """(p, grad p, g') of objective ``code`` (1: joint_centre, 2: joint_limits) at (q, q')."""
    if code == 1:
        return joint_centre_terms(q, dq, lower, upper)
    return joint_limits_terms(q, dq, lower, upper)


def objective_value(name: str, arm, q: np.ndarray) -> float:
    """p(q) of objective ``name`` for ``arm`` (an :class:`~ddarm_idic.core.model.ArmModel`)."""
    if name == "manipulability":
        return _manipulability(jacobian(arm, q))
    value, _, _ = joint_objective_terms(
        objective_code(name), np.asarray(q, dtype=float), np.zeros(arm.n), arm.lower_limits,
        arm.upper_limits,
    )
    return float(value)


def objective_gradient(name: str, arm, q: np.ndarray) -> np.ndarray:
    """grad p(q) of objective ``name`` (reference: manipulability through Pinocchio's dJ/dq)."""
    if name == "manipulability":
        return _manipulability_gradient(arm, q)
    _, g, _ = joint_objective_terms(
        objective_code(name), np.asarray(q, dtype=float), np.zeros(arm.n), arm.lower_limits,
        arm.upper_limits,
    )
    return g


__all__ = [
    "LIMIT_MARGIN", "OBJECTIVES", "OBJECTIVE_CODES", "joint_centre_terms", "joint_limits_terms",
    "joint_objective_terms", "objective_code", "objective_gradient", "objective_value",
]
