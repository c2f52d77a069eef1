"""The arm model: a Pinocchio model built from a URDF, the end-effector frame and task axes."""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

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
        Indices into (x, y, z) of the base frame that form the m task coordinates.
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

    def frame_id(self, name: str) -> int:
        """Pinocchio id of frame ``name``; ModelError if the model has no such frame."""
        if not self.model.existFrame(name):
            raise ModelError(f"frame '{name}' is not in the model (frames: {self.frame_names()})")
        return self.model.getFrameId(name)

    def frame_names(self) -> list:
        return [f.name for f in self.model.frames]


def package_share_directory() -> Path:
    """Where ``config/`` and ``launch/`` live: the ament share folder when installed, else the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory(PACKAGE_NAME))
    except Exception:  # not installed through ament (venv, source checkout)
        pass
    here = Path(__file__).resolve()
    candidates = [Path(sys.prefix) / "share" / PACKAGE_NAME]
    # colcon install without a sourced workspace: <prefix>/lib/pythonX.Y/site-packages/ddarm_idic/core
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
) -> ArmModel:
    """Build the :class:`ArmModel` from a URDF file.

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
    if model.nv == 0:
        raise ModelError(f"URDF file '{path}' has no movable joint")
    if model.nq != model.nv:
        raise ModelError(
            f"URDF file '{path}' has joints with nq != nv (continuous/floating); "
            "use revolute or prismatic joints"
        )
    axes = []
    for axis in task_axes:
        key = axis if isinstance(axis, int) else AXIS_INDEX.get(str(axis).lower())
        if key not in (0, 1, 2):
            raise ModelError(f"task axis '{axis}' is not one of x, y, z")
        axes.append(key)
    if len(set(axes)) != len(axes) or not axes:
        raise ModelError(f"task axes {list(task_axes)} must be distinct and not empty")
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
        task_axes=np.array(axes, dtype=int),
        joint_names=joint_names,
        effort_limits=effort,
        base_frame=base_frame,
        ee_frame=ee_frame,
    )
