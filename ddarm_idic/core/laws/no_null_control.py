"""``no_null_control``: eq. (28) with tau_N = 0, tau = J^T F + n; the self-motion is left to
itself.  Equations: docs/equations.md; the laws compared: docs/why_idic.md.
"""

from __future__ import annotations

import numpy as np

from .common import inertia_terms, task_force
from .interface import ControlLaw, Torques


def no_null_control_torque(J, n, Lambda, h, x, dx, reference, f, gains) -> Torques:
    """tau = tau_P + n with tau_P of eq. (28) and tau_N = 0."""
    tau_P = J.T @ task_force(Lambda, h, x, dx, reference, f, gains)
    return Torques(tau=tau_P + n, tau_P=tau_P, tau_N=np.zeros_like(tau_P), n=n)


def no_null_control_tick(idic_terms, q, dq, previous_V, f, reference, gains, secondary_task=True):
    """:func:`no_null_control_torque`; x_Nd' is the manipulability reference it does not follow.

    Returns (tau, x, x', e, e', x_N', x_Nd', V, m), tau before the torque limits.
    """
    (x, J, _H, n, Lambda, V, _dV, dx, dx_N, h, _h_N, _Lambda_N, m_value, dx_Nd, _ddx_Nd), _ = (
        inertia_terms(idic_terms, q, dq, previous_V, gains, secondary_task))
    tau = no_null_control_torque(J, n, Lambda, h, x, dx, reference, f, gains).tau
    return tau, x, dx, reference.x - x, reference.dx - dx, dx_N, dx_Nd, V, m_value


class NoNullControl(ControlLaw):
    """``no_null_control`` on tasks of position rows with the manipulability objective."""

    name = "no_null_control"
    description = "eq. 28 with tau_N = 0"
    weighting = "inertia"
    position_manipulability_only = True

    def tick(self, setup, q, dq, previous_V, f, reference, R_d, gains, secondary_task):
        return (*no_null_control_tick(
            setup.idic_terms, q, dq, previous_V, f, reference, gains, secondary_task), None)
