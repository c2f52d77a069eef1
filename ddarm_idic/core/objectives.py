"""Secondary objectives p(q) for the null motion (paper section 5, generalised).

The null velocity reference climbs the gradient of a potential p(q) inside the null space:

    x_Nd'  = kappa Lambda_N^-1 V^T grad p(q)                               (section 5)
    x_Nd'' = kappa Lambda_N^-1 [V'^T g + V^T g' - Lambda_N' x_Nd' / kappa],  g' = (d grad p/dq) q'

Objectives (``objective`` parameter of the controller):

``manipulability`` (the paper's)
    p = m(q) = sqrt(det(J J^T)); grad m from d m/d q_i = m tr(dJ/dq_i J^+)
    (:mod:`.manipulability`, :mod:`.chain_derivatives`); g' by a difference along q'.
``joint_centre``
    p = -(1/2) sum_i ((q_i - c_i) / rho_i)^2, c = (lower + upper) / 2, rho = upper - lower:
    grad p = -(q - c) / rho^2, g' = -q' / rho^2 (exact).
``joint_limits``
    p = -sum_i rho_i^2 / (4 (upper_i - q_i)(q_i - lower_i))  (the joint-range index of
    Zghal, Dubey and Euler: 1 per joint at mid-range, unbounded at a limit):
    grad p_i = rho_i^2 (upper_i + lower_i - 2 q_i) / (4 u_i^2), u_i = (upper_i - q_i)(q_i - lower_i),
    g'_i = -rho_i^2 / (2 u_i^2) [1 + (upper_i + lower_i - 2 q_i)^2 / u_i] q'_i (exact).
    Within LIMIT_MARGIN rho of a limit (or beyond it) q_i is clamped there and g'_i = 0, so
    the gradient stays finite.

Joints without finite limits (upper <= lower, or |limit| > 1e10) take no part in the
joint objectives (their gradient components are 0).
"""

from __future__ import annotations

import numpy as np

from .kinematics import jacobian
from .manipulability import manipulability, manipulability_gradient
from .small_linalg import jit

OBJECTIVES = ("manipulability", "joint_centre", "joint_limits")
OBJECTIVE_CODES = {name: code for code, name in enumerate(OBJECTIVES)}
LIMIT_MARGIN = 1e-3  # fraction of the joint range kept from a limit by joint_limits


def objective_code(name: str) -> int:
    """The integer the compiled tick uses for objective ``name``; ValueError if unknown."""
    if name not in OBJECTIVE_CODES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got '{name}'")
    return OBJECTIVE_CODES[name]


@jit
def _limited(lower, upper):
    return upper > lower and abs(lower) < 1e10 and abs(upper) < 1e10


@jit
def joint_objective_terms(code, q, dq, lower, upper):
    """(p, grad p, g') of objective ``code`` (1: joint_centre, 2: joint_limits) at (q, q')."""
    n = q.shape[0]
    g = np.zeros(n)
    dg = np.zeros(n)
    value = 0.0
    for i in range(n):
        lo, hi = lower[i], upper[i]
        if not _limited(lo, hi):
            continue
        rho = hi - lo
        if code == 1:
            d = (q[i] - 0.5 * (lo + hi)) / rho
            value -= 0.5 * d * d
            g[i] = -d / rho
            dg[i] = -dq[i] / (rho * rho)
        else:
            margin = LIMIT_MARGIN * rho
            qi = q[i]
            clamped = False
            if qi < lo + margin:
                qi, clamped = lo + margin, True
            elif qi > hi - margin:
                qi, clamped = hi - margin, True
            u = (hi - qi) * (qi - lo)
            s = hi + lo - 2.0 * qi
            value -= rho * rho / (4.0 * u)
            g[i] = rho * rho * s / (4.0 * u * u)
            if not clamped:
                dg[i] = -rho * rho / (2.0 * u * u) * (1.0 + s * s / u) * dq[i]
    return value, g, dg


def objective_value(name: str, arm, q: np.ndarray) -> float:
    """p(q) of objective ``name`` for ``arm`` (an :class:`.model.ArmModel`)."""
    if name == "manipulability":
        return manipulability(jacobian(arm, q))
    value, _, _ = joint_objective_terms(
        objective_code(name), np.asarray(q, dtype=float), np.zeros(arm.n), arm.lower_limits, arm.upper_limits
    )
    return float(value)


def objective_gradient(name: str, arm, q: np.ndarray) -> np.ndarray:
    """grad p(q) of objective ``name`` (reference: manipulability through Pinocchio's dJ/dq)."""
    if name == "manipulability":
        return manipulability_gradient(arm, q)
    _, g, _ = joint_objective_terms(
        objective_code(name), np.asarray(q, dtype=float), np.zeros(arm.n), arm.lower_limits, arm.upper_limits
    )
    return g
