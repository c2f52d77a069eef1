"""Wrench intake: a WrenchStamped's numbers into f of eq. 28 (base frame, task axes).

Decides which force a tick uses:

* the reading (force and torque in the frame ``frame_id``) minus the sensor **bias**
  (taken by ``~/zero_ft_sensor`` or set as ``ft_bias``, in the sensor's own frame),
  times the **sign** convention: ``on_environment`` (+1: the force the end-effector
  exerts on the environment, the paper's f and the simulator's convention) or
  ``on_sensor`` (-1: the force the environment exerts on the sensor, what most F/T
  sensors and force_torque_sensor_broadcaster report);
* with ``ft_tool_compensation``, less the static wrench of the declared payload as the sensor
  sees it at the tick's q (:func:`~ddarm_idic.core.payload.tool_wrench_in_frame`: -m g turned
  into the sensor frame, per orientation); the readings kept for zeroing are compensated too,
  so ``~/zero_ft_sensor`` with the tool on takes the sensor's own offset;
* rotated into the base frame with the model's frame placement at the tick's q;
  the task-axis components are f;
* a rejected reading (non-finite values, a frame the model does not have) gives the
  last valid f when it is at most ``max_age_ns`` older than the tick, else f = 0;
  a valid reading that is itself older than that gives f = 0 (the sensor stopped).

Ages are differences of stamps (the tick's time base against the wrench's stamp),
never wall time, so a lockstep run does not depend on how fast it ran.

ROS-free: numbers in, an m-vector out.
"""

from __future__ import annotations

import collections
import math

import numpy as np

from ddarm_idic.core.kinematics import force_in_task_axes
from ddarm_idic.core.payload import tool_wrench_in_frame

from .state_intake import Rejection

FT_SIGNS = {"on_environment": 1.0, "on_sensor": -1.0}
#: Valid readings remembered for zeroing the sensor (their mean is the bias).
BIAS_SAMPLES = 25


class WrenchIntake:
    """f (base frame, task axes) from a wrench reading; see the module docstring."""

    def __init__(self, arm, sign: str = "on_environment", bias=None, max_age_ns: int = 50_000_000,
                 tool=None, tool_compensation: bool = False):
        self.arm = arm
        self._data = arm.model.createData()
        # the payload at a tick time (an object with at(t_ns), e.g. runtime.gain_staging's
        # PayloadRamp), subtracted as the sensor sees it when tool_compensation is on
        self.tool = tool
        self.tool_compensation = bool(tool_compensation)
        self._frame_ids = {f.name: i for i, f in enumerate(arm.model.frames)}
        self.set_sign(sign)
        self.set_bias(bias if bias is not None else [0.0] * 6)
        self.max_age_ns = int(max_age_ns)
        self._zero = np.zeros(arm.m)
        self._last_f = self._zero.copy()
        self._last_stamp = None
        self._recent = collections.deque(maxlen=BIAS_SAMPLES)  # (frame, 6 raw values)

    def set_sign(self, sign: str):
        if sign not in FT_SIGNS:
            raise ValueError(f"ft_sign must be one of {list(FT_SIGNS)}, got {sign!r}")
        self.sign_name = sign
        self._sign = FT_SIGNS[sign]

    def set_bias(self, bias):
        values = [float(v) for v in bias]
        if len(values) != 6 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"ft_bias must be 6 finite numbers, got {bias!r}")
        self.bias = np.array(values)

    def force(self, frame_id: str, force, torque, stamp: int, q, tick_time: int):
        """(f, None) for a valid, fresh reading; else (fallback f, Rejection saying what was
        used)."""
        values = (*force, *torque)
        fid = self._frame_ids.get(frame_id)
        if fid is None:
            return self._fallback(
                tick_time, "frame", f"unknown frame '{frame_id}' (not a frame of the model)"
            )
        if not all(math.isfinite(v) for v in values):
            return self._fallback(
                tick_time, "non-finite",
                f"non-finite values (force {tuple(force)}, torque {tuple(torque)})",
            )
        raw = np.array(values, dtype=float)
        tool = self._tool_reading(fid, q, tick_time)
        self._recent.append((frame_id, raw if tool is None else raw - tool))
        if tick_time - stamp > self.max_age_ns:
            self._last_f, self._last_stamp = self._zero.copy(), None
            return self._zero.copy(), Rejection(
                "old", f"the newest WrenchStamped is {(tick_time - stamp) * 1e-9:.3f} s older than "
                f"the tick (limit {self.max_age_ns * 1e-9:.3f} s): f = 0",
            )
        f_sensor = self._sign * (raw[:3] - self.bias[:3])
        if tool is not None:
            f_sensor = f_sensor - self._sign * tool[:3]
        f = force_in_task_axes(self.arm, q, fid, f_sensor)
        self._last_f, self._last_stamp = f, stamp
        return f, None

    def _tool_reading(self, fid, q, tick_time):
        """The payload's static wrench as the raw reading carries it (6, sensor frame, the
        reading's own sign), or None when not compensated."""
        if not self.tool_compensation or self.tool is None:
            return None
        payload = self.tool.at(tick_time)
        if payload.empty:
            return None
        force, torque = tool_wrench_in_frame(self.arm, q, fid, payload, self._data)
        return self._sign * np.concatenate((force, torque))

    def _fallback(self, tick_time, kind, why):
        held = self._last_stamp is not None and tick_time - self._last_stamp <= self.max_age_ns
        used = "the last valid force" if held else "f = 0 (no valid force young enough)"
        return (self._last_f.copy() if held else self._zero.copy()), Rejection(
            kind, f"rejected WrenchStamped: {why}; using {used}"
        )

    def bias_from_recent(self):
        """(bias, frame, count): the mean raw reading of the recent valid ones in the newest
        one's frame; or (None, reason, 0) when there is none."""
        if not self._recent:
            return None, "no valid WrenchStamped received yet", 0
        frame = self._recent[-1][0]
        same = [raw for name, raw in self._recent if name == frame]
        return np.mean(same, axis=0), frame, len(same)
