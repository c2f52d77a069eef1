"""The safe command: what the arm gets when the controller cannot compute a tick.

Decides the torque for a stale input (real-time modes), an exact singularity and a
non-finite torque.  ``safe_command`` chooses:

* ``zero_torque``: tau = 0 (the arm coasts; on a gravity-loaded arm it falls);
* ``hold``: gravity compensation plus joint damping, tau = g(q) - D q' (D =
  ``hold_damping``, N m s/rad per joint): a vertical arm stays where it is and its
  motion dies out.  With fresh input (q, q') is the state itself.  While the input is
  stale, (q, q') is the model's prediction of the arm under this very command since
  the last valid state (H q'' = -D q' - C(q, q') q', integrated in 1 ms steps with
  the damping implicit, so it is stable for any D): the damping term decays as the
  arm slows instead of pushing with a velocity the arm no longer has, and the gravity
  term follows the predicted posture.

Both are clipped to the torque limits.  ROS-free: numpy arrays in model order.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

SAFE_COMMANDS = ("zero_torque", "hold")
#: Step (s) of the model's prediction of the arm under the hold command while stale.
PREDICTION_STEP = 0.001
#: The prediction stops this long (s) after the last valid state (the arm is at rest by then).
PREDICTION_MAX = 10.0


class SafeCommand:
    """zero_torque or hold (see the module docstring); torques in model order."""

    def __init__(self, arm, kind: str = "zero_torque", damping=None, torque_limits=None):
        self.arm = arm
        self._data = arm.model.createData()
        self.set_kind(kind)
        self.damping = np.zeros(arm.n) if damping is None else np.asarray(damping, dtype=float)
        self.torque_limits = (arm.effort_limits if torque_limits is None
                              else np.asarray(torque_limits))
        self._base = None  # (q, q') the prediction started from
        self._q = self._dq = None
        self._t = 0.0

    def set_kind(self, kind: str):
        if kind not in SAFE_COMMANDS:
            raise ValueError(f"safe_command must be one of {list(SAFE_COMMANDS)}, got {kind!r}")
        self.kind = kind

    def gravity(self, q):
        return pin.computeGeneralizedGravity(self.arm.model, self._data, q).copy()

    def torque(self, q, dq, elapsed_s: float = 0.0) -> np.ndarray:
        """The safe torque for the last valid state (q, q'), ``elapsed_s`` after it arrived."""
        if self.kind == "zero_torque":
            return np.zeros(self.arm.n)
        if elapsed_s > 0.0:
            q, dq = self._predicted(q, dq, min(elapsed_s, PREDICTION_MAX))
        tau = self.gravity(q) - self.damping * dq
        limits = self.torque_limits
        return np.minimum(np.maximum(tau, -limits), limits)

    def _predicted(self, q, dq, elapsed_s):
        base = self._base
        if base is None or base[0] is not q or base[1] is not dq or elapsed_s < self._t:
            self._base = (q, dq)
            self._q, self._dq, self._t = np.array(q, dtype=float), np.array(dq, dtype=float), 0.0
        model, data, D = self.arm.model, self._data, np.diag(self.damping)
        while self._t < elapsed_s - 1e-12:
            dt = min(PREDICTION_STEP, elapsed_s - self._t)
            qk, dqk = self._q, self._dq
            H = pin.crba(model, data, qk)
            H = np.triu(H) + np.triu(H, 1).T
            coriolis = pin.nonLinearEffects(model, data, qk, dqk) - self.gravity(qk)
            # H (dq+ - dq) / dt = g - D dq+ - (n - g) + ... with tau = g - D dq+: implicit damping
            dq_next = np.linalg.solve(H + dt * D, H @ dqk - dt * coriolis)
            self._q, self._dq = qk + dt * dq_next, dq_next
            self._t += dt
        return self._q, self._dq
