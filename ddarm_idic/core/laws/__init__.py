"""The control laws, one file each behind one interface (:class:`.interface.ControlLaw`), and
their registry: ``idic`` (``idic.py``: W = H, eqs. 28-29, compiled; the default),
``identity_weighting`` (``identity_weighting.py``: eq. 23 with W = I), ``projected_osc``
(``projected_osc.py``: tau = J^T F + n + (I - J^T Jbar^T) tau_0), ``no_null_control``
(``no_null_control.py``: eq. 28 with tau_N = 0).  Equations: docs/equations.md; the four
compared: docs/why_idic.md.
"""

from __future__ import annotations

from .common import dynamically_consistent_inverse, manipulability_joint_velocity, task_force
from .comparison import null_velocity_error_h
from .identity_weighting import (
    IdentityWeighting,
    extended_impedance_torque,
    identity_weighting_tick,
)
from .idic import Idic, idic_torque, idic_torque_arrays, idic_torque_from_errors
from .interface import ControlLaw, ImpedanceGains, LawSetup, TaskReference, Torques
from .no_null_control import NoNullControl, no_null_control_torque
from .projected_osc import (
    ProjectedOsc,
    null_torque_projector,
    projected_osc_secondary_torque,
    projected_osc_torque,
)

#: every law by name, in the order of :data:`LAWS`
LAW_BY_NAME: dict[str, ControlLaw] = {
    law.name: law for law in (Idic(), IdentityWeighting(), ProjectedOsc(), NoNullControl())
}
LAWS = tuple(LAW_BY_NAME)
DEFAULT_LAW = "idic"
# the joint-space metric W each law decomposes with ("inertia": W = H, "identity": W = I)
LAW_WEIGHTING = {name: law.weighting for name, law in LAW_BY_NAME.items()}
LAW_DESCRIPTIONS = {name: law.description for name, law in LAW_BY_NAME.items()}


def check_law(law: str) -> str:
    """``law`` if it is one of :data:`LAWS`, else ValueError naming them."""
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got '{law}'")
    return law


__all__ = [
    "DEFAULT_LAW", "LAWS", "LAW_BY_NAME", "LAW_DESCRIPTIONS", "LAW_WEIGHTING",
    "ControlLaw", "IdentityWeighting", "Idic", "ImpedanceGains", "LawSetup", "NoNullControl",
    "ProjectedOsc", "TaskReference", "Torques", "check_law", "dynamically_consistent_inverse",
    "extended_impedance_torque", "identity_weighting_tick", "idic_torque", "idic_torque_arrays",
    "idic_torque_from_errors", "manipulability_joint_velocity", "no_null_control_torque",
    "null_torque_projector", "null_velocity_error_h", "projected_osc_secondary_torque",
    "projected_osc_torque", "task_force",
]
