"""The arm-model parameters every model-loading node shares, and the model they choose.

:data:`MODEL_PARAMETERS` (read-only) name the URDF or a named arm, the end-effector, the task
and the joints order; :func:`load_model` builds the ArmModel from their values (StartupError
with one line on any problem). Tables: docs/nodes.md.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ddarm_idic.core.model import ArmModel, ModelError, load_arm_model
from ddarm_idic.core.robots import ARMS
from ddarm_idic.core.task import NAMED_TASKS, task_rows

from .parameters import Spec, StartupError, one_of

#: ``task`` values: the planar axes of ``task_axes`` (as before), or a named task of the core.
TASKS = ("axes",) + tuple(NAMED_TASKS)
ARM_NAMES = ("",) + tuple(sorted(ARMS))

MODEL_PARAMETERS = (
    Spec("arm", "", f"a named arm of the package ({' | '.join(sorted(ARMS))}): its URDF (panda: "
         "from the installed example-robot-data) and its locked joints; empty: urdf_path; both "
         "set: a start-up error", one_of(ARM_NAMES), True,
         constraints="'' | " + " | ".join(sorted(ARMS))),
    Spec("urdf_path", "", "URDF of the arm; empty: the package's config/ddarm2.urdf (or the URDF "
         "of arm)", read_only=True),
    Spec("locked_joints", [], "URDF joints removed from the model and held at 0 (mid-range when 0 "
         "is outside the limits), e.g. a gripper's fingers; empty: none (with arm: that arm's, "
         "e.g. the Panda's two finger joints)", read_only=True, type="string_array"),
    Spec("task", "axes", "the task: axes (the base-frame axes of task_axes, the planar arm's x, "
         "y) | position (x, y, z: m = 3) | pose (x, y, z and the orientation, log map of SO(3): "
         "m = 6); a task_axes override that is not the task's rows is a start-up error",
         one_of(TASKS), True, constraints=" | ".join(TASKS)),
    Spec("ee_frame", "ee_link", "frame whose origin is the end-effector point x = k(q) (eq. 1)",
         read_only=True),
    Spec("task_axes", ["x", "y"], "with task: axes, the rows of the end-effector twist (x, y, z, "
         "rx, ry, rz) that form the m task coordinates; quote them in YAML", read_only=True),
    Spec("gravity", [0.0, 0.0, -9.81], "gravity vector in the base frame (m/s^2), three doubles",
         read_only=True),
    Spec("joints", ["joint1", "joint2", "joint3"], "joint names in the order of "
         "/effort_controller/commands data (all URDF joints, a permutation of them)",
         read_only=True),
)
MODEL_PARAMETER_NAMES = tuple(spec.name for spec in MODEL_PARAMETERS)
_SPECS = {spec.name: spec for spec in MODEL_PARAMETERS}


def _first_line(exc) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _check(values, name):
    why = _SPECS[name].check(values[name])
    if why:
        raise StartupError(f"invalid parameter {name}: {why}")


def model_choice(values: Mapping, overridden=(), urdf_from_topic: bool = False):
    """(urdf path or None, locked joints, task axes) of the model parameters' ``values``;
    ``overridden``: the names the node's overrides set. StartupError for a contradiction:
    ``arm`` with ``urdf_path`` (or with a URDF from the topic), an unknown ``arm`` or
    ``task``, or a ``task_axes`` override that is not the ``task``'s rows."""
    arm_name, urdf, task = values["arm"], values["urdf_path"], values["task"]
    locked = list(values["locked_joints"])
    _check(values, "arm")
    if arm_name and (urdf or urdf_from_topic):
        source = "urdf_path" if urdf else "model_source robot_description"
        raise StartupError(f"arm '{arm_name}' and {source} both give the URDF: set only one")
    _check(values, "task")
    axes = list(values["task_axes"])
    if task != "axes":
        overridden = "task_axes" in overridden
        try:
            same = overridden and list(task_rows(axes)) == list(task_rows(task))
        except ValueError:
            same = False
        if overridden and not same:
            raise StartupError(
                f"task '{task}' (axes {list(NAMED_TASKS[task])}) contradicts task_axes {axes}: "
                "leave task_axes out, or use task: axes")
        axes = list(NAMED_TASKS[task])
    if arm_name:
        spec = ARMS[arm_name]
        try:
            urdf = str(spec.urdf_path())
        except ModelError as exc:
            raise StartupError(f"arm '{arm_name}': {_first_line(exc)}") from None
        if not locked:
            locked = list(spec.locked_joints)
    return (urdf or None), locked, axes


def load_model(values: Mapping, overridden=(), urdf_path=None) -> ArmModel:
    """The ArmModel of the model parameters' ``values`` (StartupError on any problem);
    ``urdf_path``: a URDF file that replaces the parameters' (robot_description)."""
    urdf, locked, axes = model_choice(values, overridden, urdf_from_topic=urdf_path is not None)
    try:
        arm = load_arm_model(
            urdf_path or urdf,
            ee_frame=values["ee_frame"],
            task_axes=axes,
            gravity=list(values["gravity"]),
            locked_joints=locked or None,
        )
        joint_order(arm, values["joints"])
    except ModelError as exc:
        raise StartupError(_first_line(exc)) from None
    return arm


def joint_order(arm: ArmModel, joints: Sequence[str]) -> np.ndarray:
    """Model velocity index of every name in ``joints`` (ModelError unless a permutation).

    ``command[i]`` belongs to joint ``joints[i]``, so ``tau[order] = command``.
    """
    joints = list(joints)
    model_names = list(arm.joint_names)
    if len(joints) != len(set(joints)):
        raise ModelError(f"joints {joints} contain duplicates")
    unknown = [name for name in joints if name not in model_names]
    if unknown:
        raise ModelError(f"joints {unknown} are not in the URDF (joints: {model_names})")
    missing = [name for name in model_names if name not in joints]
    if missing:
        raise ModelError(f"joints must list every URDF joint; missing {missing}")
    model = arm.model
    return np.array([model.joints[model.getJointId(name)].idx_v for name in joints], dtype=int)
