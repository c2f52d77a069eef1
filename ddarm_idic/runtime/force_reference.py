"""The desired contact force f_d from a wrench reference (``~/wrench_reference``), per tick.

A wrench (force, torque) in the base frame or in the end-effector frame is the wrench the
end-effector is to exert on the environment at its origin (the convention of the measured f,
eq. 3; ``ft_sign`` does not apply).  Each tick it becomes f_d = [R F; R T] on the task rows, R
the rotation of its frame at the tick's q (identity for the base frame), so a wrench in the
end-effector frame turns with the hand.  docs/equations.md "Desired contact force f_d";
docs/nodes.md.  ROS-free.
"""

from __future__ import annotations

import math

import numpy as np

from ddarm_idic.core.kinematics import frame_rotation

#: Largest |component| of a wrench reference (N, N m): a sanity bound, so R F stays finite.
MAX_WRENCH = 1e6


class ForceReference:
    """f_d of the newest valid wrench reference (None: none, or all zero)."""

    def __init__(self, arm, base_frame: str):
        self.arm = arm
        self.base_frame = base_frame
        self.frames = (base_frame, arm.ee_frame)
        self._rows = np.asarray(arm.task_axes)
        self.frame = None  # frame of the wrench in force (None: no force reference)
        self._wrench = None  # the 6 values in that frame
        self._base_f_d = None  # f_d of a base-frame wrench (fixed)

    def offer(self, frame_id: str, force, torque) -> str | None:
        """Take a wrench reference; None when taken, else why not (the previous one stays)."""
        if frame_id not in self.frames:
            return (f"frame_id '{frame_id}' is neither the base frame '{self.base_frame}' nor the "
                    f"end-effector frame '{self.arm.ee_frame}'")
        try:
            values = [float(v) for v in (*force, *torque)]
        except (TypeError, ValueError):
            return "force and torque must be 3 numbers each"
        if len(values) != 6:
            return f"force and torque must be 3 numbers each, got {len(values)} values"
        for name, v in zip(("force.x", "force.y", "force.z", "torque.x", "torque.y", "torque.z"),
                           values):
            if not math.isfinite(v):
                return f"{name} is not finite ({v})"
            if abs(v) > MAX_WRENCH:
                return f"{name} = {v:g} is beyond +-{MAX_WRENCH:g}"
        wrench = np.array(values)
        if not wrench.any():
            self.frame = self._wrench = self._base_f_d = None  # f_d = 0: none
            return None
        self.frame, self._wrench = frame_id, wrench
        self._base_f_d = wrench[self._rows].copy() if frame_id == self.base_frame else None
        return None

    def clear(self):
        """No force reference any more (f_d = 0; a deactivated controller)."""
        self.frame = self._wrench = self._base_f_d = None

    @property
    def active(self) -> bool:
        return self.frame is not None

    def describe(self) -> str:
        if self.frame is None:
            return "none (f_d = 0)"
        w = np.round(self._wrench, 6).tolist()
        return f"force {w[:3]} N, torque {w[3:]} N m in '{self.frame}'"

    def at(self, q) -> np.ndarray | None:
        """f_d (task rows, base frame) at the configuration q; None without a force reference."""
        if self.frame is None:
            return None
        if self._base_f_d is not None:
            return self._base_f_d.copy()
        R = frame_rotation(self.arm, q, self.arm.ee_frame_id)
        w = self._wrench
        return np.concatenate((R @ w[:3], R @ w[3:]))[self._rows]
