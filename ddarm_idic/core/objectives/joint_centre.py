"""The joint-centre objective: p = -(1/2) sum_i ((q_i - c_i) / rho_i)^2, c = (lower + upper) / 2,
rho = upper - lower; grad p = -(q - c) / rho^2, g' = -q' / rho^2 (exact).  docs/equations.md.
"""

from __future__ import annotations

import numpy as np

from ..small_linalg import jit
from .joint_range import has_finite_range


@jit
def joint_centre_terms(q, dq, lower, upper):
    """(p, grad p, g') of the joint-centre objective at (q, q')."""
    n = q.shape[0]
    g = np.zeros(n)
    dg = np.zeros(n)
    value = 0.0
    for i in range(n):
        lo, hi = lower[i], upper[i]
        if not has_finite_range(lo, hi):
            continue
        rho = hi - lo
        d = (q[i] - 0.5 * (lo + hi)) / rho
        value -= 0.5 * d * d
        g[i] = -d / rho
        dg[i] = -dq[i] / (rho * rho)
    return value, g, dg
