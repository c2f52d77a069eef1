"""Arms the package knows by name: the paper's planar arm and the Franka Emika Panda.

``panda`` is the Panda of ``example-robot-data`` (the Pinocchio team's robot set, a PyPI
package: its URDF files are installed under ``<site-packages>/cmeel.prefix/share/
example-robot-data/robots``; on a ROS install the ``example-robot-data`` package's share
folder has the same ``robots`` tree).  Nothing is downloaded at run time.

The Panda model is ``panda_description/urdf/panda.urdf`` with the two finger joints locked
(closed, at 0: their 15 g each stay on the hand), so n = 7; the end-effector frame is
``panda_hand_tcp`` (the tool centre point between the fingertips, 0.1034 m beyond the hand
flange), the base frame ``panda_link0`` (z up, gravity on).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .model import ArmModel, ModelError, default_urdf_path, load_arm_model

EXAMPLE_ROBOT_DATA = "example-robot-data"
MODEL_DIR_ENV = "EXAMPLE_ROBOT_DATA_MODEL_DIR"  # the variable example-robot-data's loaders read
PANDA_URDF = "panda_description/urdf/panda.urdf"


def example_robot_data_dir() -> Path:
    """The ``robots`` folder of the installed example-robot-data.

    Looked up in this order: ``$EXAMPLE_ROBOT_DATA_MODEL_DIR``; the ament index (a ROS
    install of ``example-robot-data``); ``cmeel.prefix/share/example-robot-data/robots``
    beside every entry of ``sys.path`` (the PyPI wheel).  ModelError when none exists.
    """
    candidates = []
    if os.environ.get(MODEL_DIR_ENV):
        candidates.append(Path(os.environ[MODEL_DIR_ENV]))
    try:
        from ament_index_python.packages import get_package_share_directory

        candidates.append(Path(get_package_share_directory(EXAMPLE_ROBOT_DATA)) / "robots")
    except Exception:  # not a ROS install, or the package is not in the ament index
        pass
    for entry in sys.path:
        if entry:
            candidates.append(
                Path(entry) / "cmeel.prefix" / "share" / EXAMPLE_ROBOT_DATA / "robots")
    for candidate in candidates:
        if (candidate / PANDA_URDF).is_file():
            return candidate
    raise ModelError(
        f"the robot models of '{EXAMPLE_ROBOT_DATA}' are not installed "
        f"(pip install {EXAMPLE_ROBOT_DATA}, or set {MODEL_DIR_ENV} to its 'robots' folder)"
    )


def panda_urdf_path() -> Path:
    """``panda.urdf`` of the installed example-robot-data."""
    return example_robot_data_dir() / PANDA_URDF


@dataclass(frozen=True)
class ArmSpec:
    """How to build a named arm: URDF, end-effector frame, joints to lock, default task."""

    urdf: object  # a Path, or a callable returning one (looked up when the arm is built)
    ee_frame: str
    default_task: tuple
    locked_joints: tuple = ()
    gravity: tuple = (0.0, 0.0, -9.81)
    # joint positions near which the initial configuration is searched (None: the arm's default)
    seed: tuple | None = None
    notes: dict = field(default_factory=dict)

    def urdf_path(self) -> Path:
        return Path(self.urdf() if callable(self.urdf) else self.urdf)


# Franka's "ready" posture: the hand points down in front of the robot
PANDA_READY = (0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398)

ARMS = {
    "ddarm2": ArmSpec(urdf=default_urdf_path, ee_frame="ee_link", default_task=("x", "y")),
    "panda": ArmSpec(
        urdf=panda_urdf_path,
        ee_frame="panda_hand_tcp",
        default_task=("x", "y", "z", "rx", "ry", "rz"),
        locked_joints=("panda_finger_joint1", "panda_finger_joint2"),
        seed=PANDA_READY,
    ),
}


def load_named_arm(name: str, task=None, ee_frame: str | None = None) -> ArmModel:
    """The :class:`ArmModel` of arm ``name`` (a key of :data:`ARMS`) for ``task`` (a task name
    such as ``position`` or ``pose``, or axis names; default: the arm's default task)."""
    if name not in ARMS:
        raise ModelError(f"arm '{name}' is not one of {sorted(ARMS)}")
    spec = ARMS[name]
    return load_arm_model(
        spec.urdf_path(),
        ee_frame=ee_frame or spec.ee_frame,
        task_axes=spec.default_task if task is None else task,
        gravity=spec.gravity,
        locked_joints=spec.locked_joints or None,
    )
