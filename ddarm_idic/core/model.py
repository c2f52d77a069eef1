"""The arm model: a Pinocchio model built from a URDF, the end-effector frame and task axes.

Task axes are rows of the end-effector twist (:mod:`.task`): ``x``, ``y``, ``z`` (position
of the frame origin in the base frame) and ``rx``, ``ry``, ``rz`` (orientation), or a task
name (``position``, ``pose``).  Joints that are not part of the arm (a gripper's fingers)
can be locked at fixed positions (Pinocchio's ``buildReducedModel``).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .task import has_orientation, position_rows, task_rows

PACKAGE_NAME = "ddarm_idic"
AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


class ModelError(ValueError):
    """The URDF or the frame/axis choice cannot give a valid arm model."""


@dataclass
class ArmModel:
    """A Pinocchio model plus what the decomposition needs to know about the task.

    Attributes
    ----------
    model, data:
        Pinocchio model and its workspace (``data`` is scratch memory, not state).
    ee_frame_id:
        Frame whose origin is the end-effector point ``x = k(q)`` (eq. 1).
    task_axes:
        Rows of the end-effector twist (0-2 position x, y, z; 3-5 orientation) that form
        the m task coordinates, position rows first (:func:`.task.task_rows`).
    joint_names:
        Names of the n actuated joints in model order.
    effort_limits:
        Per-joint torque limits from the URDF (N m).
    """

    model: pin.Model
    data: pin.Data
    ee_frame_id: int
    task_axes: np.ndarray
    joint_names: tuple
    effort_limits: np.ndarray
    base_frame: str
    ee_frame: str

    @property
    def n(self) -> int:
        """Number of joints n."""
        return self.model.nv

    @property
    def m(self) -> int:
        """Task dimension m."""
        return len(self.task_axes)

    @property
    def r(self) -> int:
        """Degree of redundancy r = n - m."""
        return self.n - self.m

    def __post_init__(self):
        # derived once (the task is fixed for a model): read on every tick and step
        self._position_axes = position_rows(self.task_axes)
        self._has_orientation = has_orientation(self.task_axes)

    @property
    def position_axes(self) -> np.ndarray:
        """The task rows that are position coordinates (indices into the origin p)."""
        return self._position_axes

    @property
    def has_orientation(self) -> bool:
        """True when the task has orientation rows (pose task)."""
        return self._has_orientation

    @property
    def lower_limits(self) -> np.ndarray:
        """Joint position lower limits from the URDF (rad or m)."""
        return np.array(self.model.lowerPositionLimit, dtype=float)

    @property
    def upper_limits(self) -> np.ndarray:
        """Joint position upper limits from the URDF (rad or m)."""
        return np.array(self.model.upperPositionLimit, dtype=float)

    def frame_id(self, name: str) -> int:
        """Pinocchio id of frame ``name``; ModelError if the model has no such frame."""
        if not self.model.existFrame(name):
            raise ModelError(f"frame '{name}' is not in the model (frames: {self.frame_names()})")
        return self.model.getFrameId(name)

    def frame_names(self) -> list:
        return [f.name for f in self.model.frames]


def package_share_directory() -> Path:
    """Where ``config/`` and ``launch/`` live: the ament share folder when installed, else the
    source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory(PACKAGE_NAME))
    except Exception:  # not installed through ament (venv, source checkout)
        pass
    here = Path(__file__).resolve()
    candidates = [Path(sys.prefix) / "share" / PACKAGE_NAME]
    # colcon install without a sourced workspace:
    # <prefix>/lib/pythonX.Y/site-packages/ddarm_idic/core
    candidates += [parent / "share" / PACKAGE_NAME for parent in here.parents]
    for candidate in candidates:
        if (candidate / "config" / "ddarm2.urdf").is_file():
            return candidate
    return here.parents[2]  # source checkout / editable install: the repository


def default_urdf_path() -> Path:
    return package_share_directory() / "config" / "ddarm2.urdf"


def default_config_path() -> Path:
    return package_share_directory() / "config" / "ddarm_idic.yaml"


def load_arm_model(
    urdf_path: str | os.PathLike | None = None,
    ee_frame: str = "ee_link",
    task_axes=("x", "y"),
    gravity=(0.0, 0.0, -9.81),
    locked_joints=None,
) -> ArmModel:
    """Build the :class:`ArmModel` from a URDF file.

    ``task_axes``: names (``x`` .. ``rz``) or a task name (``position``, ``pose``).
    ``locked_joints``: joint names, or a mapping name -> position, removed from the model
    and held at that position (default 0, or the middle of the limits when 0 is outside).

    Raises :class:`ModelError` with a readable message when the file is missing or
    invalid, the frame does not exist, or the model has joints that are not 1-DoF
    (the core works on q in R^n with nq = nv).
    """
    path = Path(urdf_path) if urdf_path else default_urdf_path()
    if not path.is_file():
        raise ModelError(f"URDF file '{path}' does not exist")
    try:
        model = pin.buildModelFromUrdf(str(path))
    except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with its own text
        raise ModelError(f"URDF file '{path}' could not be parsed: {exc}") from exc
    if locked_joints:
        model = _locked(model, locked_joints, path)
    if model.nv == 0:
        raise ModelError(f"URDF file '{path}' has no movable joint")
    if model.nq != model.nv:
        raise ModelError(
            f"URDF file '{path}' has joints with nq != nv (continuous/floating); "
            "use revolute or prismatic joints"
        )
    try:
        axes = task_rows(task_axes)
    except ValueError as exc:
        raise ModelError(str(exc)) from None
    if len(axes) >= model.nv:
        raise ModelError(
            f"task dimension m={len(axes)} must be smaller than the number of joints n={model.nv} "
            "for a redundant arm"
        )
    gravity = np.asarray(gravity, dtype=float)
    if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
        raise ModelError(f"gravity must be three finite numbers, got {gravity.tolist()}")
    model.gravity.linear = gravity
    if not model.existFrame(ee_frame):
        raise ModelError(
            f"end-effector frame '{ee_frame}' is not in '{path}' "
            f"(frames: {[f.name for f in model.frames]})"
        )
    joint_names = tuple(model.names[1:])
    effort = np.array(model.effortLimit, dtype=float)
    base_frame = model.frames[1].name if len(model.frames) > 1 else "universe"
    return ArmModel(
        model=model,
        data=model.createData(),
        ee_frame_id=model.getFrameId(ee_frame),
        task_axes=axes,
        joint_names=joint_names,
        effort_limits=effort,
        base_frame=base_frame,
        ee_frame=ee_frame,
    )


def _locked(model, locked_joints, path):
    """``model`` without the joints of ``locked_joints`` (held at their given positions)."""
    positions = dict(locked_joints) if hasattr(locked_joints, "items") else {
        name: None for name in locked_joints
    }
    q_ref = pin.neutral(model)
    ids = []
    for name, value in positions.items():
        if not model.existJointName(name):
            raise ModelError(
                f"joint '{name}' to lock is not in '{path}' (joints: {list(model.names[1:])})"
            )
        joint_id = model.getJointId(name)
        joint = model.joints[joint_id]
        if joint.nq != 1:
            raise ModelError(f"joint '{name}' to lock must have one coordinate")
        lower = model.lowerPositionLimit[joint.idx_q]
        upper = model.upperPositionLimit[joint.idx_q]
        if value is None:
            value = 0.0 if lower <= 0.0 <= upper else 0.5 * (lower + upper)
        q_ref[joint.idx_q] = float(value)
        ids.append(joint_id)
    return pin.buildReducedModel(model, ids, q_ref)


def with_inertia_changes(arm: ArmModel, link_mass_scale: float = 1.0,
                         payload_mass: float = 0.0) -> ArmModel:
    """A copy of ``arm`` whose links are heavier or lighter and which may carry a payload: the
    plant of a model-mismatch run (the controller keeps ``arm``).

    ``link_mass_scale`` scales every link's spatial inertia (mass and rotational inertia about
    the centre of mass, which stays where it is): H(q) and the gravity torque scale by it.
    ``payload_mass`` (kg) is a point mass at the end-effector frame's origin, added to the
    inertia of the joint that carries the frame: H gains m J_v^T J_v (J_v the origin's linear
    Jacobian).  Kinematics, limits and frames are unchanged.
    """
    scale, payload = float(link_mass_scale), float(payload_mass)
    if not (np.isfinite(scale) and scale > 0.0):
        raise ModelError(f"link mass scale must be a positive number, got {link_mass_scale}")
    if not (np.isfinite(payload) and payload >= 0.0):
        raise ModelError(f"payload mass must be >= 0 kg, got {payload_mass}")
    model = arm.model.copy()
    for i in range(1, model.njoints):
        inertia = model.inertias[i]
        model.inertias[i] = pin.Inertia(inertia.mass * scale, inertia.lever.copy(),
                                        inertia.inertia * scale)
    if payload > 0.0:
        frame = model.frames[arm.ee_frame_id]
        point = pin.Inertia(payload, np.zeros(3), np.zeros((3, 3)))
        joint = frame.parentJoint
        model.inertias[joint] = model.inertias[joint] + frame.placement.act(point)
    return ArmModel(
        model=model, data=model.createData(), ee_frame_id=arm.ee_frame_id,
        task_axes=arm.task_axes, joint_names=arm.joint_names,
        effort_limits=arm.effort_limits, base_frame=arm.base_frame, ee_frame=arm.ee_frame,
    )
