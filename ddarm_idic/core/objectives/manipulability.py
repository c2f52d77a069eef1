"""The paper's secondary objective (section 5): the manipulability m(q) = sqrt(det(J J^T)) and
its gradient (reference functions; the compiled tick's are in :mod:`..chain_derivatives`).
Equations: docs/equations.md.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import jacobian, jacobian_partial_derivatives
from ..model import ArmModel


def manipulability(J: np.ndarray) -> float:
    """m(q) = sqrt(det(J J^T)) (Yoshikawa's measure)."""
    return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))


def manipulability_gradient_from(J: np.ndarray, dJ_dq: np.ndarray) -> np.ndarray:
    """grad m with d m / d q_i = m tr(dJ/dq_i J^+), J^+ = J^T (J J^T)^-1.

    From d det(A) = det(A) tr(A^-1 dA) with A = J J^T; ``dJ_dq`` is (n, m, n).
    """
    JJt = J @ J.T
    m_value = np.sqrt(max(np.linalg.det(JJt), 0.0))
    J_pinv = J.T @ np.linalg.inv(JJt)
    # tr(dJ_i J^+) = sum_ab dJ_i[a, b] J^+[b, a]
    return m_value * np.einsum("iab,ba->i", dJ_dq, J_pinv)


def manipulability_gradient(arm: ArmModel, q: np.ndarray) -> np.ndarray:
    """grad m(q), n-vector."""
    return manipulability_gradient_from(jacobian(arm, q), jacobian_partial_derivatives(arm, q))
