"""The simulator's start pose and contact from its parameter values (docs/nodes.md#simulator).

ROS-free: a dict of parameter values in, a start configuration, a contact object and the
log texts out; :class:`StartPoseError` carries the one-line reason a start pose is refused.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ddarm_idic.core.contact import ContactPlane, Wall
from ddarm_idic.core.initial import DEFAULT_SEED, InitialConfigurationError, initial_configuration
from ddarm_idic.core.robots import ARMS


class StartPoseError(ValueError):
    """No start configuration for these parameter values (the node's start-up error)."""


def contact_from(values: dict):
    """The contact of ``wall_enabled``, ``wall_point``/``wall_normal`` (a plane) or the paper's
    wall at ``wall_position``, with ``wall_stiffness``; None: no wall."""
    if not values["wall_enabled"]:
        return None
    if len(values["wall_normal"]):
        return ContactPlane.through(values["wall_point"], values["wall_normal"],
                                    values["wall_stiffness"])
    return Wall(position=values["wall_position"], stiffness=values["wall_stiffness"])


def start_configuration(arm, values: dict) -> np.ndarray:
    """q0: ``initial_joint_positions``, or the optimum of ``initial_objective`` on the
    self-motion at ``initial_ee_position`` (and ``initial_ee_orientation``), searched from
    ``initial_seed`` (empty: the named arm's seed, or the planar arm's)."""
    q0, x0 = values["initial_joint_positions"], values["initial_ee_position"]
    if len(q0) > 0:
        return np.array(q0, dtype=float)
    orientation = list(values["initial_ee_orientation"])
    if arm.has_orientation and not orientation:
        raise StartPoseError(
            "initial_ee_orientation: the task has orientation rows: give the start "
            "orientation (a unit quaternion x, y, z, w) or initial_joint_positions")
    seed = list(values["initial_seed"])
    if not seed:
        spec = ARMS.get(values["arm"])
        if spec is not None and spec.seed is not None:
            seed = list(spec.seed)
        elif arm.n == len(DEFAULT_SEED):
            seed = list(DEFAULT_SEED)
        else:
            raise StartPoseError(
                f"initial_seed: no default seed for a {arm.n}-joint arm: give initial_seed "
                "(joint positions near the start) or initial_joint_positions")
    rotation = None
    if orientation:
        x, y, z, w = orientation
        rotation = np.asarray(pin.Quaternion(w, x, y, z).toRotationMatrix())
    try:
        return initial_configuration(arm, x0=np.array(x0, dtype=float), seed=seed,
                                     rotation=rotation, objective=values["initial_objective"])
    except InitialConfigurationError as exc:
        raise StartPoseError(f"initial_ee_position {list(x0)}: {exc}") from None


def model_text(arm) -> str:
    return (f"{arm.n} joints {list(arm.joint_names)}, end-effector {arm.ee_frame}, task rows "
            f"{arm.task_axes.tolist()} (m = {arm.m}), gravity "
            f"{arm.model.gravity.linear.tolist()} m/s^2")


def contact_text(wall) -> str:
    if wall is None:
        return "wall disabled"
    if isinstance(wall, ContactPlane):
        return (f"contact plane through {list(wall.point)} m, normal "
                f"{np.round(wall.normal, 6).tolist()}, K_e = {wall.stiffness:g} N/m")
    return f"wall at x = {wall.position:g} m, K_e = {wall.stiffness:g} N/m"
