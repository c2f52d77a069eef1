"""A tool with a payload on the end-effector: its rigid-body inertia added to the last body of
the Pinocchio model (gravity, H, Lambda and the decomposition include it), and its static
wrench as an F/T sensor sees it.  Equations: docs/equations.md ("A tool with a payload").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .model import ArmModel

#: Sanity bounds of a payload: mass (kg), centre of mass distance (m), inertia (kg m^2).
MAX_PAYLOAD_MASS = 1000.0
MAX_PAYLOAD_COM = 10.0
MAX_PAYLOAD_INERTIA = 1000.0
_UPPER = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))  # ixx iyy izz ixy ixz iyz


@dataclass(frozen=True)
class Payload:
    """Mass (kg), centre of mass (m, end-effector frame) and rotational inertia about the centre
    of mass (kg m^2, end-effector axes: ixx, iyy, izz, ixy, ixz, iyz)."""

    mass: float = 0.0
    com: tuple = (0.0, 0.0, 0.0)
    inertia: tuple = (0.0,) * 6

    @property
    def empty(self) -> bool:
        return self.mass == 0.0 and not any(self.inertia)

    def spatial(self) -> pin.Inertia:
        """The payload's spatial inertia in the end-effector frame."""
        ixx, iyy, izz, ixy, ixz, iyz = (float(v) for v in self.inertia)
        rotational = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        return pin.Inertia(float(self.mass), np.array(self.com, dtype=float), rotational)


def payload_problem(mass, com, inertia) -> str | None:
    """Why (mass, com, inertia) is not a physical payload, or None.

    mass in [0, MAX_PAYLOAD_MASS] kg; com 3 finite values within +-MAX_PAYLOAD_COM m; inertia 6
    finite values (ixx, iyy, izz, ixy, ixz, iyz) of a positive semi-definite matrix whose
    principal moments satisfy the triangle inequality (a real body's).
    """
    try:
        mass = float(mass)
        com = [float(v) for v in com]
        inertia = [float(v) for v in inertia]
    except (TypeError, ValueError):
        return "must be numbers"
    if not (math.isfinite(mass) and 0.0 <= mass <= MAX_PAYLOAD_MASS):
        return f"payload_mass must be in [0, {MAX_PAYLOAD_MASS:g}] kg, got {mass!r}"
    if len(com) != 3 or not all(math.isfinite(v) and abs(v) <= MAX_PAYLOAD_COM for v in com):
        return f"payload_com must be 3 finite values within +-{MAX_PAYLOAD_COM:g} m, got {com}"
    if len(inertia) != 6 or not all(
            math.isfinite(v) and abs(v) <= MAX_PAYLOAD_INERTIA for v in inertia):
        return (f"payload_inertia must be 6 finite values (ixx iyy izz ixy ixz iyz) within "
                f"+-{MAX_PAYLOAD_INERTIA:g} kg m^2, got {inertia}")
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    moments = np.linalg.eigvalsh(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))
    tol = 1e-9 * max(1.0, float(np.abs(moments).max()))
    if moments[0] < -tol:
        return f"payload_inertia must be positive semi-definite (principal moments {moments})"
    a, b, c = moments
    if a + b < c - tol:
        return (f"payload_inertia is not a body's: principal moments {moments.tolist()} break "
                "the triangle inequality (I1 + I2 >= I3)")
    return None


def blend(a: Payload, b: Payload, s: float) -> Payload:
    """(1 - s) a + s b as mass distributions (linear in the inertial parameters: a body): the mass
    and first moment blended, the inertia about the new centre of mass by the parallel-axis
    theorem, a sum of positive semi-definite terms (no cancellation that could make it
    indefinite)."""
    if s <= 0.0:
        return a
    if s >= 1.0:
        return b
    weights = ((1.0 - s, a), (s, b))
    mass = sum(w * p.mass for w, p in weights)
    com = np.zeros(3)
    if mass > 0.0:
        com = sum(w * p.mass * np.asarray(p.com, dtype=float) for w, p in weights) / mass
    inertia = np.zeros((3, 3))
    for w, p in weights:
        d = np.asarray(p.com, dtype=float) - com
        inertia += w * (p.spatial().inertia + p.mass * ((d @ d) * np.eye(3) - np.outer(d, d)))
    return Payload(float(mass), tuple(float(c) for c in com),
                   tuple(float(inertia[i, j]) for i, j in _UPPER))


class PayloadCarrier:
    """Puts a payload on ``arm``'s model in place: the inertia of the joint that carries the
    end-effector frame is its own (remembered here) plus the payload's, moved from the frame.
    Everything reading ``arm.model`` (the controller's terms, the safe command's gravity, the
    state predictor) sees it from the next call on."""

    def __init__(self, arm: ArmModel):
        self.arm = arm
        frame = arm.model.frames[arm.ee_frame_id]
        self.joint = frame.parentJoint
        self.placement = frame.placement.copy()
        self.base = arm.model.inertias[self.joint].copy()
        self.payload = Payload()

    def set(self, payload: Payload):
        model = self.arm.model
        if payload.empty:  # exactly the model's own inertia (no rounding of an addition)
            model.inertias[self.joint] = self.base.copy()
        else:
            model.inertias[self.joint] = self.base + self.placement.act(payload.spatial())
        self.payload = payload


def with_payload(arm: ArmModel, payload: Payload) -> ArmModel:
    """A copy of ``arm`` (own model and data) carrying ``payload``: a plant with a tool.  The
    model is copied as it is: a payload a PayloadCarrier put on ``arm`` is in the copy too."""
    copy = ArmModel(
        model=arm.model.copy(), data=None, ee_frame_id=arm.ee_frame_id, task_axes=arm.task_axes,
        joint_names=arm.joint_names, effort_limits=arm.effort_limits, base_frame=arm.base_frame,
        ee_frame=arm.ee_frame,
    )
    PayloadCarrier(copy).set(payload)
    copy.data = copy.model.createData()
    return copy


def tool_wrench_in_frame(arm: ArmModel, q, frame_id: int, payload: Payload, data=None):
    """(force, torque) the static payload puts on a sensor in frame ``frame_id`` at q, in that
    frame, in the convention of f (exerted by the end-effector on what is beyond it): the hand
    holds the tool up, f = -m g (base frame), torque c x f about the sensor origin (c: the
    centre of mass from it)."""
    model = arm.model
    data = data if data is not None else arm.data
    pin.framesForwardKinematics(model, data, q)
    sensor = data.oMf[frame_id]
    com_world = data.oMf[arm.ee_frame_id].act(np.array(payload.com, dtype=float))
    force_base = -payload.mass * np.asarray(model.gravity.linear, dtype=float)
    force = sensor.rotation.T @ force_base
    lever = sensor.actInv(com_world)
    return force, np.cross(lever, force)
