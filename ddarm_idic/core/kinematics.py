"""Task-space kinematics (eqs. 1-2): x = k(q), J(q), h = J'(q, q') q'.

The task rows are rows of the end-effector twist in the base (world) frame (see
:mod:`.task`): the position rows are components of the frame origin p, the orientation
rows components of the angular velocity.  Jacobians are Pinocchio frame Jacobians in
LOCAL_WORLD_ALIGNED, whose linear rows are exactly dp/dq and whose angular rows map q'
to the base-frame angular velocity; h = J'q' is the frame's classical acceleration at
q'' = 0 in the same frame.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .model import ArmModel

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def end_effector_position(arm: ArmModel, q: np.ndarray) -> np.ndarray:
    """x = k(q) (eq. 1): the position rows of the task (all m coordinates for a position task)."""
    pin.forwardKinematics(arm.model, arm.data, q)
    pin.updateFramePlacement(arm.model, arm.data, arm.ee_frame_id)
    return arm.data.oMf[arm.ee_frame_id].translation[arm.position_axes].copy()


def end_effector_pose(arm: ArmModel, q: np.ndarray):
    """(p, R): origin (3) and rotation (3 x 3) of the end-effector frame in the base frame at q."""
    pin.forwardKinematics(arm.model, arm.data, q)
    pin.updateFramePlacement(arm.model, arm.data, arm.ee_frame_id)
    placement = arm.data.oMf[arm.ee_frame_id]
    return placement.translation.copy(), placement.rotation.copy()


def jacobian(arm: ArmModel, q: np.ndarray) -> np.ndarray:
    """J(q) = dk/dq (eq. 1), m x n."""
    J6 = pin.computeFrameJacobian(arm.model, arm.data, q, arm.ee_frame_id, LWA)
    return J6[arm.task_axes, :].copy()


def jacobian_time_derivative(arm: ArmModel, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """J'(q, q') = dJ/dt along the velocity q', m x n."""
    pin.computeJointJacobiansTimeVariation(arm.model, arm.data, q, dq)
    dJ6 = pin.getFrameJacobianTimeVariation(arm.model, arm.data, arm.ee_frame_id, LWA)
    return dJ6[arm.task_axes, :].copy()


def task_drift(arm: ArmModel, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """h(q, q') = J'(q, q') q' (eq. 2): the task acceleration at zero joint acceleration,
    Pinocchio's classical acceleration of the frame (origin acceleration p'', angular
    acceleration omega') at q'' = 0, in the base frame."""
    pin.forwardKinematics(arm.model, arm.data, q, dq, np.zeros(arm.n))
    pin.updateFramePlacement(arm.model, arm.data, arm.ee_frame_id)
    acceleration = pin.getFrameClassicalAcceleration(arm.model, arm.data, arm.ee_frame_id, LWA)
    return acceleration.vector[arm.task_axes].copy()


def jacobian_partial_derivatives(arm: ArmModel, q: np.ndarray) -> np.ndarray:
    """dJ/dq_i for every joint i, as an (n, m, n) array.

    J' is linear in q' (J' = sum_i dJ/dq_i q'_i), so the time variation of J along
    the unit velocity e_i is dJ/dq_i.
    """
    n = arm.n
    out = np.empty((n, arm.m, n))
    unit = np.zeros(n)
    for i in range(n):
        unit[:] = 0.0
        unit[i] = 1.0
        out[i] = jacobian_time_derivative(arm, q, unit)
    return out


def frame_rotation(arm: ArmModel, q: np.ndarray, frame_id: int) -> np.ndarray:
    """Rotation (3 x 3) of frame ``frame_id`` in the world (base) frame at q."""
    pin.forwardKinematics(arm.model, arm.data, q)
    pin.updateFramePlacement(arm.model, arm.data, frame_id)
    return arm.data.oMf[frame_id].rotation.copy()


def force_in_task_axes(
    arm: ArmModel, q: np.ndarray, frame_id: int, force: np.ndarray
) -> np.ndarray:
    """A force measured in frame ``frame_id`` (3-vector), as the m task components in the base
    frame.

    f_base = R_base_frame(q) f_frame; the task rows of the wrench (f_base; 0) at the
    end-effector origin (a point contact there: no moment) are what eq. (28) uses as f.
    """
    f_base = frame_rotation(arm, q, frame_id) @ np.asarray(force, dtype=float)
    if not arm.has_orientation:
        return f_base[arm.task_axes]
    return np.concatenate((f_base, np.zeros(3)))[arm.task_axes]


def wrench_in_task_axes(arm: ArmModel, force_base: np.ndarray) -> np.ndarray:
    """The task rows of the wrench (f; 0) that a point contact at the end-effector origin
    exerts with the base-frame force ``force_base`` (3): f for the position rows, 0 moment."""
    return np.concatenate((np.asarray(force_base, dtype=float), np.zeros(3)))[arm.task_axes]
