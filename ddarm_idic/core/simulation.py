"""Forward simulation of the arm against the wall (eq. 3 with the contact of section 5).

q'' = H^-1 (tau - n - J^T f(x)),  f from :class:`ddarm_idic.core.contact.Wall`.

Two integrators, both at the paper's 25 kHz (dt = 40 us):

* ``semi_implicit_euler`` (default): v += dt q''(q, v); q += dt v.  Symplectic,
  one ABA per step.  The stiffest mode is the wall contact, omega = sqrt(K_e /
  Lambda_xx) ~ 2.6e2 rad/s for this arm, so omega dt ~ 0.01: the scheme is
  stable and neither adds nor removes energy from the spring; its first-order
  error over the 6 s scenario stays far below the controller's tracking error
  (checked against RK4 in the tests).
* ``rk4``: classic fourth-order Runge-Kutta, four ABA calls per step; the
  accurate reference.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .contact import Wall
from .kinematics import LWA
from .model import ArmModel

INTEGRATORS = ("semi_implicit_euler", "rk4")


class ArmSimulator:
    """State (t, q, q') of the arm and one integration step at a time."""

    def __init__(
        self,
        arm: ArmModel,
        wall: Wall | None,
        q0: np.ndarray,
        dq0: np.ndarray | None = None,
        dt: float = 4e-5,
        integrator: str = "semi_implicit_euler",
        clip_effort: bool = True,
    ):
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got '{integrator}'")
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"time step must be positive, got {dt}")
        self.arm = arm
        self.wall = wall
        self.dt = dt
        self.integrator = integrator
        self.clip_effort = clip_effort
        self.t = 0.0
        self.step_count = 0
        self.q = np.array(q0, dtype=float)
        self.dq = np.zeros(arm.n) if dq0 is None else np.array(dq0, dtype=float)
        self.tau = np.zeros(arm.n)
        self._data = arm.model.createData()  # own workspace: never shares with a controller
        self._normal = None if wall is None else np.asarray(wall.normal, dtype=float)
        self.force = np.zeros(arm.m)  # f at the current state, on the environment
        self.x = self._position(self.q)
        self.force = self._force(self.x)

    def set_torque(self, tau: np.ndarray):
        """Zero-order hold: the torque applied until the next call."""
        tau = np.asarray(tau, dtype=float)
        if self.clip_effort:
            limits = self.arm.effort_limits
            tau = np.clip(tau, -limits, limits)
        self.tau = tau

    def _position(self, q):
        model, data, fid = self.arm.model, self._data, self.arm.ee_frame_id
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        return data.oMf[fid].translation[self.arm.task_axes].copy()

    def _force(self, x):
        if self.wall is None:
            return np.zeros(self.arm.m)
        return self.wall.force(x)

    def _acceleration(self, q, dq, f=None):
        """q'' at (q, q') with the held torque and the wall force f at x(q) (computed if None)."""
        model, data, fid = self.arm.model, self._data, self.arm.ee_frame_id
        if f is None:
            f = self._force(self._position(q))
        tau = self.tau
        if f.any():
            J = pin.computeFrameJacobian(model, data, q, fid, LWA)[self.arm.task_axes, :]
            tau = tau - J.T @ f
        return pin.aba(model, data, q, dq, tau).copy()

    def step(self):
        """Advance one dt with the held torque."""
        dt = self.dt
        q, dq = self.q, self.dq
        if self.integrator == "semi_implicit_euler":
            # the force at the current state was computed at the end of the last step
            dq = dq + dt * self._acceleration(q, dq, self.force)
            q = q + dt * dq
        else:
            a1 = self._acceleration(q, dq, self.force)
            q2, v2 = q + 0.5 * dt * dq, dq + 0.5 * dt * a1
            a2 = self._acceleration(q2, v2)
            q3, v3 = q + 0.5 * dt * v2, dq + 0.5 * dt * a2
            a3 = self._acceleration(q3, v3)
            q4, v4 = q + dt * v3, dq + dt * a3
            a4 = self._acceleration(q4, v4)
            q = q + dt / 6.0 * (dq + 2.0 * v2 + 2.0 * v3 + v4)
            dq = dq + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        self.q, self.dq = q, dq
        self.step_count += 1
        self.t = self.step_count * dt
        self.x = self._position(q)
        self.force = self._force(self.x)
