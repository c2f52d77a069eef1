"""Task coordinates: rows of the end-effector twist, position and orientation errors (eqs. 1-2, 20).

A task is a selection of rows of the 6-D twist of the end-effector frame in the base
frame (Pinocchio's LOCAL_WORLD_ALIGNED: the velocity of the frame origin, then the
angular velocity, both in base axes):

    rows 0, 1, 2  (``x``, ``y``, ``z``):    the origin's position p, x' = v = J_v q'
    rows 3, 4, 5  (``rx``, ``ry``, ``rz``): the orientation R,         omega = J_w q'

so J is those rows of the 6 x n frame Jacobian and h = J' q' those rows of the frame's
classical acceleration at q'' = 0 (eq. 2).  Named tasks:

    ``position``  x, y, z              m = 3 (r = 4 on a 7-joint arm)
    ``pose``      x, y, z, rx, ry, rz  m = 6 (r = 1 on a 7-joint arm)

and any other subset, e.g. the planar arm's ``x, y`` (m = 2), which is the paper's.

Errors (e = x_d - x of eq. 20).  Position rows: e_p = p_d - p.  Orientation rows: the
log map of SO(3) in the base frame,

    e_o = log(R_d R^T)   (rotation vector, |e_o| <= pi, see :func:`.small_linalg.rotation_log`)

the rotation that takes the current orientation to the desired one, expressed in base
axes.  K_o e_o is exactly the restoring torque of the potential (1/2) k |e_o|^2 under a
base-frame perturbation of R (the axis of E = R_d R^T is an eigenvector of the Jacobians
of log), so J^T K_d e is conservative.  The velocity and acceleration errors of the law
(eqs. 28-29) are twist errors, e' = x_d' - J q' (omega_d - omega for the orientation
rows) and x_d'' = (a_d, omega_d'); d/dt e_o differs from omega_d - omega only at second
order in |e_o| (:func:`orientation_error_rate`, tested against finite differences).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .small_linalg import jit, rotation_log

AXIS_INDEX = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}
AXIS_NAMES = ("x", "y", "z", "rx", "ry", "rz")
NAMED_TASKS = {
    "position": ("x", "y", "z"),
    "pose": ("x", "y", "z", "rx", "ry", "rz"),
}


def task_rows(axes) -> np.ndarray:
    """Rows of the twist for task axes given by name (``x`` .. ``rz``) or index (0-5), or by a
    task name of :data:`NAMED_TASKS`; position rows first, then orientation rows, in the
    order given within each group.  ValueError for anything else."""
    if isinstance(axes, str):
        if axes not in NAMED_TASKS:
            raise ValueError(f"task '{axes}' is not one of {sorted(NAMED_TASKS)}")
        axes = NAMED_TASKS[axes]
    rows = []
    for axis in axes:
        if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
            key = int(axis) if 0 <= int(axis) <= 5 else None
        else:
            key = AXIS_INDEX.get(str(axis).strip().lower())
        if key is None:
            raise ValueError(f"task axis '{axis}' is not one of {', '.join(AXIS_NAMES)}")
        rows.append(key)
    if not rows or len(set(rows)) != len(rows):
        raise ValueError(f"task axes {list(axes)} must be distinct and not empty")
    position = [row for row in rows if row < 3]
    orientation = [row for row in rows if row >= 3]
    return np.array(position + orientation, dtype=int)


def position_rows(rows) -> np.ndarray:
    """The rows of ``rows`` that are position coordinates (indices into p)."""
    rows = np.asarray(rows)
    return rows[rows < 3]


def has_orientation(rows) -> bool:
    """True when the task has orientation rows (then the reference carries R_d)."""
    return bool(np.any(np.asarray(rows) >= 3))


def orientation_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """e_o = log(R_d R^T), the base-frame rotation vector from R to R_d."""
    return rotation_log(np.ascontiguousarray(R_d @ R.T))


def orientation_error_rate(R_d, R, omega_d, omega) -> np.ndarray:
    """d/dt log(R_d R^T) for R_d' = [omega_d]x R_d, R' = [omega]x R (base-frame angular velocities).

    With E = R_d R^T, E' = [omega_d - E omega]x E; a base-frame perturbation exp([d]x) E =
    E exp([E^T d]x), so
    d/dt log E = Jlog(E) E^T (omega_d - E omega) = Jlog(E) (E^T omega_d - omega),
    Jlog = Pinocchio's Jlog3 (derivative of log(E exp([v]x)) in v).  At E = I it is omega_d - omega.
    """
    E = R_d @ R.T
    return pin.Jlog3(E) @ (E.T @ np.asarray(omega_d, dtype=float) - np.asarray(omega, dtype=float))


@jit
def task_error(axes, p, R, x_d, R_d):
    """e = x_d - x on the task rows (eq. 20): x_d[a] - p[axes[a]] for a position row (x_d holds
    the position rows, first), log(R_d R^T)[axes[a] - 3] for an orientation row.

    R and R_d are read only when the task has orientation rows.
    """
    m = axes.shape[0]
    e = np.empty(m)
    log_needed = False
    for a in range(m):
        if axes[a] < 3:
            e[a] = x_d[a] - p[axes[a]]
        else:
            log_needed = True
    if log_needed:
        E = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                acc = 0.0
                for k in range(3):
                    acc += R_d[i, k] * R[j, k]
                E[i, j] = acc
        e_o = rotation_log(E)
        for a in range(m):
            if axes[a] >= 3:
                e[a] = e_o[axes[a] - 3]
    return e


def rotation_about(axis, angle: float) -> np.ndarray:
    """exp([angle * axis]x) for a unit (or any non-zero) axis."""
    axis = np.asarray(axis, dtype=float)
    return np.asarray(pin.exp3(angle * axis / np.linalg.norm(axis)), dtype=float)
