"""Forward simulation of the arm against the wall (eq. 3 with the contact of section 5).

q'' = H^-1 (tau - n - J_c^T f(x)),  f from a contact object of :mod:`ddarm_idic.core.contact`
(:class:`~ddarm_idic.core.contact.Wall` in the task coordinates, or a
:class:`~ddarm_idic.core.contact.ContactPlane` at the end-effector origin), J_c the rows
of the frame Jacobian the contact acts on.  Any URDF arm (1-DoF joints).

Two integrators, both at the paper's 25 kHz (dt = 40 us):

* ``semi_implicit_euler`` (default): v += dt q''(q, v); q += dt v.  Symplectic,
  one ABA per step.  The stiffest mode is the wall contact, omega = sqrt(K_e /
  Lambda_xx) ~ 2.6e2 rad/s for this arm, so omega dt ~ 0.01: the scheme is
  stable and neither adds nor removes energy from the spring; its first-order
  error over the 6 s scenario stays far below the controller's tracking error
  (checked against RK4 in the tests).
* ``rk4``: classic fourth-order Runge-Kutta, four ABA calls per step; the
  accurate reference.

The simulator node runs 25 000 steps per second of sim time, so the semi-implicit Euler
step against the paper's :class:`~ddarm_idic.core.contact.Wall` (or none) has a fast path,
:meth:`ArmSimulator._step_euler_wall`: the same arithmetic in the same order (bit for bit
the general step, checked by a test) with fewer Python calls per step.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .contact import Wall
from .kinematics import LWA
from .model import ArmModel
from .payload import Payload, with_payload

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
        payload: Payload | None = None,
    ):
        if payload is not None and not payload.empty:
            arm = with_payload(arm, payload)  # the plant carries the tool (its own model copy)
        self.payload = payload
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got '{integrator}'")
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"time step must be positive, got {dt}")
        self.arm = arm
        self.dt = dt
        self.integrator = integrator
        self.wall = wall  # a contact object (Wall, ContactPlane) or None
        self.clip_effort = clip_effort
        self.t = 0.0
        self.step_count = 0
        self.q = np.array(q0, dtype=float)
        self.dq = np.zeros(arm.n) if dq0 is None else np.array(dq0, dtype=float)
        self.tau = np.zeros(arm.n)
        self.ddq = np.zeros(arm.n)  # q'' of the last step (the payload's load on the sensor)
        self._data = arm.model.createData()  # own workspace: never shares with a controller
        self._position_axes = np.asarray(arm.position_axes)
        self.force = np.zeros(arm.m)  # f at the current state, on the environment (task rows)
        self._f_contact = np.zeros(0)  # the same force on the contact's rows
        self.p = self._origin(self.q)  # end-effector origin (3), base frame
        self.x = self.p[self._position_axes]  # its task position rows
        self.force = self._force(self.p, self.x)

    @property
    def wall(self):
        """The contact object (or None); may be replaced between steps."""
        return self._contact

    @wall.setter
    def wall(self, contact):
        self._contact = contact
        axes = self.arm.task_axes
        if contact is None:
            self._rows = None
        elif contact.rows is None:  # Wall: the task coordinates
            self._rows = axes[: len(contact.normal)]
        else:
            self._rows = np.asarray(contact.rows, dtype=int)
        # the contact force is the task's f as it is (the paper's wall) or mapped into the task rows
        self._same_rows = self._rows is not None and np.array_equal(self._rows, axes)
        # the contact reads the task position x itself (the paper's wall): no second indexing
        self._reads_x = self._same_rows and np.array_equal(self._rows, self.arm.position_axes)
        self._prepare_fast_path(contact)
        if hasattr(self, "p"):  # replaced while running: the force of the new contact, now
            self.force = self._force(self.p, self.x)

    def _prepare_fast_path(self, contact):
        """Constants of :meth:`_step_euler_wall` for ``contact`` (a Wall in the task
        coordinates, or None), or disable the fast path."""
        wall = type(contact) is Wall and self._reads_x
        self._fast = self.integrator == "semi_implicit_euler" and (contact is None or wall)
        if not self._fast:
            return
        self._no_contact_rows = np.zeros(0)
        if contact is None:
            self._free_force = np.zeros(self.arm.m)
            self._free_force.flags.writeable = False
            return
        normal = np.asarray(contact.normal, dtype=float)
        # Wall.penetration: max(0, normal . x[:k] - position); for an axis normal (one entry
        # +-1, the rest 0) the dot product is exactly +-x[i], else it is np.dot as there
        axis = np.flatnonzero(normal)
        self._wall_axis = int(axis[0]) if len(axis) == 1 and abs(normal[axis[0]]) == 1.0 else None
        self._wall_sign = float(normal[axis[0]]) if self._wall_axis is not None else 0.0
        self._wall_normal = normal
        self._wall_k = len(normal)
        self._wall_position = float(contact.position)
        self._wall_stiffness = contact.stiffness
        # Wall.force at zero penetration: stiffness * 0.0 * normal (signed zeros as there)
        self._free_force = contact.stiffness * 0.0 * normal
        self._free_force.flags.writeable = False
        self._rows_index = np.asarray(self._rows)

    contact = wall

    def set_torque(self, tau: np.ndarray):
        """Zero-order hold: the torque applied until the next call."""
        tau = np.asarray(tau, dtype=float)
        if self.clip_effort:
            limits = self.arm.effort_limits
            tau = np.clip(tau, -limits, limits)
        self.tau = tau

    def _origin(self, q):
        """End-effector origin p(q) (3), base frame."""
        model, data, fid = self.arm.model, self._data, self.arm.ee_frame_id
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        return data.oMf[fid].translation.copy()

    def _contact_wrench(self, p):
        """f of the contact at origin p, on the contact's rows (``self._rows``)."""
        return self._contact.force(p[self._rows])

    def _force(self, p, x):
        """f at origin p (task position x) on the task rows (kept on the contact's rows too)."""
        if self._contact is None:
            self._f_contact = np.zeros(0)
            return np.zeros(self.arm.m)
        f = self._f_contact = self._contact.force(x) if self._reads_x else self._contact_wrench(p)
        if self._same_rows:
            return f
        wrench = np.zeros(6)
        wrench[self._rows] = f
        return wrench[self.arm.task_axes]

    @property
    def contact_force(self) -> np.ndarray:
        """The contact force on the environment at the current state, base frame (3)."""
        wrench = np.zeros(6)
        if self._rows is not None and self._f_contact.size:
            wrench[self._rows[: self._f_contact.size]] = self._f_contact
        return wrench[:3]

    def sensor_force(self, frame_id: int) -> np.ndarray:
        """What an F/T sensor in frame ``frame_id`` between the arm and the tool reads (3, in
        that frame, the convention of f: exerted on what is beyond it): the contact force plus,
        with a payload, the force that holds and accelerates it, m (a_c - g), a_c the classical
        acceleration of its centre of mass at the current state with the last step's q''."""
        force = self.contact_force
        model, data = self.arm.model, self._data
        if self.payload is not None and not self.payload.empty:
            frame = model.frames[self.arm.ee_frame_id]
            joint = frame.parentJoint
            pin.forwardKinematics(model, data, self.q, self.dq, self.ddq)
            c = frame.placement.act(np.array(self.payload.com, dtype=float))  # joint frame
            v, a = data.v[joint], data.a[joint]
            w = v.angular
            a_c = a.linear + np.cross(a.angular, c) + np.cross(w, v.linear + np.cross(w, c))
            a_c = data.oMi[joint].rotation @ a_c
            force = force + self.payload.mass * (a_c - model.gravity.linear)
        pin.framesForwardKinematics(model, data, self.q)
        return data.oMf[frame_id].rotation.T @ force

    def _acceleration(self, q, dq, f=None):
        """q'' at (q, q') with the held torque and the contact force f at p(q) (on the
        contact's rows; computed if None)."""
        model, data, fid = self.arm.model, self._data, self.arm.ee_frame_id
        if f is None:
            f = self._contact_wrench(self._origin(q)) if self._contact is not None else np.zeros(0)
        tau = self.tau
        if f.any():
            J = pin.computeFrameJacobian(model, data, q, fid, LWA)[self._rows, :]
            tau = tau - J.T @ f
        return pin.aba(model, data, q, dq, tau)  # a new array (Pinocchio returns a copy)

    def step(self):
        """Advance one dt with the held torque."""
        if self._fast:
            self._step_euler_wall()
            return
        dt = self.dt
        q, dq = self.q, self.dq
        # the force at the current state was computed at the end of the last step
        f_now = self.force if self._same_rows or self._contact is None else self._f_contact
        if self.integrator == "semi_implicit_euler":
            self.ddq = self._acceleration(q, dq, f_now)
            dq = dq + dt * self.ddq
            q = q + dt * dq
        else:
            a1 = self._acceleration(q, dq, f_now)
            q2, v2 = q + 0.5 * dt * dq, dq + 0.5 * dt * a1
            a2 = self._acceleration(q2, v2)
            q3, v3 = q + 0.5 * dt * v2, dq + 0.5 * dt * a2
            a3 = self._acceleration(q3, v3)
            q4, v4 = q + dt * v3, dq + dt * a3
            a4 = self._acceleration(q4, v4)
            q = q + dt / 6.0 * (dq + 2.0 * v2 + 2.0 * v3 + v4)
            self.ddq = (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0
            dq = dq + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        self.q, self.dq = q, dq
        self.step_count += 1
        self.t = self.step_count * dt
        self.p = self._origin(q)
        self.x = self.p[self._position_axes]
        self.force = self._force(self.p, self.x)

    def _step_euler_wall(self):
        """:meth:`step` for ``semi_implicit_euler`` against a :class:`Wall` (or no contact):
        v += dt q''(q, v, f); q += dt v; then p(q), x, f(x), with the operations of the
        general path in the same order (so bit for bit its result), fewer Python calls."""
        model, data, fid = self.arm.model, self._data, self.arm.ee_frame_id
        dt = self.dt
        q, dq, tau, f = self.q, self.dq, self.tau, self.force
        if f is not self._free_force and f.any():
            J = pin.computeFrameJacobian(model, data, q, fid, LWA)[self._rows, :]
            tau = tau - J.T @ f
        self.ddq = pin.aba(model, data, q, dq, tau)
        dq = dq + dt * self.ddq
        q = q + dt * dq
        self.q, self.dq = q, dq
        self.step_count += 1
        self.t = self.step_count * dt
        pin.forwardKinematics(model, data, q)
        p = self.p = pin.updateFramePlacement(model, data, fid).translation  # a copy
        x = self.x = p[self._position_axes]
        contact = self._contact
        if contact is None:
            self._f_contact = self._no_contact_rows
            self.force = self._free_force
            return
        axis = self._wall_axis
        if axis is not None:
            along = float(x[axis]) if self._wall_sign > 0.0 else -float(x[axis])
        else:
            along = float(np.dot(self._wall_normal, x[: self._wall_k]))
        penetration = max(0.0, along - self._wall_position)
        if penetration == 0.0:
            self.force = self._f_contact = self._free_force
        else:
            self.force = self._f_contact = self._wall_stiffness * penetration * self._wall_normal
