"""One Pinocchio pass per control tick: every kinematic and dynamic term the decomposition needs.

The single-quantity functions in :mod:`kinematics` and :mod:`dynamics` are the
reference; :func:`robot_terms` computes the same quantities sharing the forward
passes, which is what the 250 Hz controller calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .dynamics import symmetric_from_upper
from .kinematics import LWA
from .model import ArmModel


@dataclass
class RobotTerms:
    """Kinematic and dynamic terms at (q, q')."""

    q: np.ndarray
    dq: np.ndarray
    x: np.ndarray  # k(q), eq. 1
    dx: np.ndarray  # J q', eq. 1
    J: np.ndarray  # eq. 1
    dJ: np.ndarray  # J'
    h: np.ndarray  # J' q', eq. 2
    H: np.ndarray  # eq. 3
    dH: np.ndarray  # H'
    n: np.ndarray  # eq. 3


def robot_terms(arm: ArmModel, q: np.ndarray, dq: np.ndarray) -> RobotTerms:
    """x, x', J, J', h, H, H', n at (q, q') from three Pinocchio calls."""
    model, data, fid, axes = arm.model, arm.data, arm.ee_frame_id, arm.task_axes
    pin.computeAllTerms(model, data, q, dq)  # kinematics, joint Jacobians, CRBA, NLE
    H = symmetric_from_upper(data.M)
    n = data.nle.copy()
    pin.updateFramePlacement(model, data, fid)
    x = data.oMf[fid].translation[axes].copy()
    J = pin.getFrameJacobian(model, data, fid, LWA)[axes, :]
    pin.computeJointJacobiansTimeVariation(model, data, q, dq)
    dJ = pin.getFrameJacobianTimeVariation(model, data, fid, LWA)[axes, :]
    C = pin.computeCoriolisMatrix(model, data, q, dq)
    return RobotTerms(
        q=q, dq=dq, x=x, dx=J @ dq, J=J, dJ=dJ, h=dJ @ dq, H=H, dH=C + C.T, n=n
    )
