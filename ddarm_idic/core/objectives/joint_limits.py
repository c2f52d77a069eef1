"""The joint-limits objective, the joint-range index of Zghal, Dubey and Euler (1 per joint at
mid-range, unbounded at a limit): p = -sum_i rho_i^2 / (4 u_i),
u_i = (upper_i - q_i)(q_i - lower_i),
grad p_i = rho_i^2 (upper_i + lower_i - 2 q_i) / (4 u_i^2),
g'_i = -rho_i^2 / (2 u_i^2) [1 + (upper_i + lower_i - 2 q_i)^2 / u_i] q'_i (exact).
Within LIMIT_MARGIN rho of a limit (or beyond it) q_i is clamped there and g'_i = 0, so the
gradient stays finite.  docs/equations.md.
"""

from __future__ import annotations

import numpy as np

from ..small_linalg import jit
from .joint_range import has_finite_range

LIMIT_MARGIN = 1e-3  # fraction of the joint range kept from a limit


@jit
def joint_limits_terms(q, dq, lower, upper):
    """(p, grad p, g') of the joint-limits objective at (q, q')."""
    n = q.shape[0]
    g = np.zeros(n)
    dg = np.zeros(n)
    value = 0.0
    for i in range(n):
        lo, hi = lower[i], upper[i]
        if not has_finite_range(lo, hi):
            continue
        rho = hi - lo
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
