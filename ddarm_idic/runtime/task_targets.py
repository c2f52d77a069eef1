"""The target of every tick for any task: a TaskReference (x_d, x_d', x_d'' and R_d).

Decides the target from the :class:`~.reference_joiner.ReferenceJoiner` (hold point,
reference or a join, which never jumps):

* a task of position rows only: the joiner's x_d, x_d', x_d'' as they are (the paper's);
* a task with orientation rows: the joiner works on y = (p_rows, phi), phi the rotation
  vector of the orientation about an **anchor** rotation R_a, R = exp([phi]x) R_a
  (:func:`.pose_reference.rotation_vector_rates` for phi', phi'').  The anchor is the
  arm's orientation whenever the joiner checks the target (a new reference, a restart, the
  end of a stale period), so the arm is at phi = 0 there, a hold holds R_a and a join is a
  quintic in (p, phi) from the arm's pose to the target's.  While the reference is
  tracked as is (no join), its R_d, omega_d, omega_d' are passed through unchanged.
  A join to an orientation more than pi from the arm's takes the short way round.
  A join from another source's reference state (:meth:`TaskTargets.join_from`) is anchored at
  that state's R_d instead: phi = 0, phi' = omega_d, phi'' = omega_d' there.

The joiner's speed and acceleration limits then bound the norm of the whole y' (m/s
and rad/s together).  ROS-free.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.kinematics import end_effector_pose, end_effector_position, jacobian, LWA
from ddarm_idic.core.task import task_error

from .pose_reference import angular_rates, rotation_vector_rates


def joiner_dimension(arm) -> int:
    """Coordinates the joiner works on: m, or the position rows + 3 with orientation rows."""
    return arm.m if not arm.has_orientation else len(arm.position_axes) + 3


class _Anchored:
    """A PoseReference seen by the joiner: y, y', y'' about the anchor of ``targets``."""

    def __init__(self, reference, targets):
        self.reference = reference
        self.targets = targets
        self.times = reference.times
        self.m = targets.dimension

    @property
    def duration(self):
        return self.reference.duration

    def sample(self, t):
        p, v, a, R, w, dw = self.reference.sample_pose(t)
        phi = np.asarray(pin.log3(R @ self.targets.anchor.T), dtype=float)
        dphi, ddphi = rotation_vector_rates(phi, w, dw)
        return np.concatenate((p, phi)), np.concatenate((v, dphi)), np.concatenate((a, ddphi))


class TaskTargets:
    """The target at every tick (module docstring); ``joiner`` of :func:`joiner_dimension`."""

    def __init__(self, arm, joiner):
        self.arm = arm
        self.joiner = joiner
        self.orientation = arm.has_orientation
        self.dimension = joiner_dimension(arm)
        self.anchor = np.eye(3)
        self._mp = len(arm.position_axes)
        self._rows = np.asarray(arm.task_axes)[self._mp:] - 3  # orientation rows of omega
        self._axes = np.ascontiguousarray(arm.task_axes, dtype=np.int64)
        self.reference = None  # the PoseReference (orientation tasks)

    def set_reference(self, reference, start_ns: int):
        """A new valid reference (SampledReference, or PoseReference for orientation tasks)."""
        if self.orientation:
            self.reference = reference
            self.joiner.set_reference(_Anchored(reference, self), start_ns)
        else:
            self.joiner.set_reference(reference, start_ns)

    def forget_reference(self):
        """Drop the reference (a deactivated controller); the next tick holds the arm."""
        self.reference = None
        self.joiner.forget_reference()

    def join_from(self, state: TaskReference):
        """The next :meth:`sample` joins the reference (set first) from ``state``, the reference
        state of the source that drove until now (runtime/reference_source.py), not the arm."""
        if not self.orientation:
            self.joiner.join_from((state.x, state.dx, state.ddx))
            return
        mp = self._mp
        w, dw = np.zeros(3), np.zeros(3)  # rates about axes outside the task rows: taken as 0
        w[self._rows], dw[self._rows] = state.dx[mp:], state.ddx[mp:]
        self.anchor = np.array(state.rotation, dtype=float)  # phi = 0 at the state's R_d
        self.joiner.join_from((np.concatenate((state.x, np.zeros(3))),
                               np.concatenate((state.dx[:mp], w)),
                               np.concatenate((state.ddx[:mp], dw))))

    def arm_reference(self, q, dq) -> TaskReference:
        """The arm at (q, q') as a reference state: its pose and twist, no acceleration."""
        arm, mp = self.arm, self._mp
        x, v = self._arm_state(q, dq)
        zero = np.zeros(arm.m)
        if not self.orientation:
            return TaskReference(x, v, zero)
        R = end_effector_pose(arm, q)[1]
        return TaskReference(x[:mp], np.concatenate((v[:mp], v[mp:][self._rows])), zero, R)

    def _arm_state(self, q, dq):
        arm = self.arm
        if not self.orientation:
            return end_effector_position(arm, q), jacobian(arm, q) @ dq
        p, _ = end_effector_pose(arm, q)
        J6 = pin.computeFrameJacobian(arm.model, arm.data, q, arm.ee_frame_id, LWA)
        twist = J6 @ dq
        # at the anchor (the arm's R): phi = 0, phi' = omega
        return np.concatenate((p[arm.position_axes], np.zeros(3))), np.concatenate(
            (twist[arm.position_axes], twist[3:]))

    def sample(self, t_ns: int, q, dq):
        """(TaskReference, secondary_task, JoinEvent or None) at the tick time ``t_ns`` for the
        arm at (q, q') (the predicted state with latency compensation)."""
        joiner = self.joiner
        if not self.orientation:
            x_d, dx_d, ddx_d, secondary, event = joiner.sample(t_ns, lambda: self._arm_state(q, dq))
            return TaskReference(x_d, dx_d, ddx_d), secondary, event
        if joiner._check and not joiner.joins_from_state:
            # the joiner compares the target with the arm at this tick: re-anchor
            self.anchor = end_effector_pose(self.arm, q)[1]
        y, dy, ddy, secondary, event = joiner.sample(t_ns, lambda: self._arm_state(q, dq))
        if joiner.join is None and joiner.reference is not None:
            p, v, a, R, w, dw = self.reference.sample_pose((t_ns - joiner.start_ns) * 1e-9)
            return self._task_reference(p, v, a, R, w, dw), secondary, event
        return self._from_coordinates(y, dy, ddy), secondary, event

    def _from_coordinates(self, y, dy, ddy):
        mp = self._mp
        phi = y[mp:]
        w, dw = angular_rates(phi, dy[mp:], ddy[mp:])
        R = np.asarray(pin.exp3(phi), dtype=float) @ self.anchor
        return self._task_reference(y[:mp], dy[:mp], ddy[:mp], R, w, dw)

    def _task_reference(self, p, v, a, R, w, dw):
        rows = self._rows
        return TaskReference(np.asarray(p, dtype=float), np.concatenate((v, w[rows])),
                             np.concatenate((a, dw[rows])), R)

    def target_at(self, t_ns: int) -> TaskReference:
        """The target at ``t_ns`` as the last :meth:`sample` left it (no checks)."""
        joiner = self.joiner
        if not self.orientation:
            return TaskReference(*joiner.target_at(t_ns))
        if (joiner.join is None or t_ns >= joiner.join.end_ns) and joiner.reference is not None:
            return self._task_reference(
                *self.reference.sample_pose((t_ns - joiner.start_ns) * 1e-9))
        return self._from_coordinates(*joiner.target_at(t_ns))

    def error_at(self, t_ns: int, q) -> np.ndarray:
        """e = x_d - x of the arm at q against the target at ``t_ns`` (eq. 20; log(R_d R^T) on
        the orientation rows)."""
        return self.error_against(self.target_at(t_ns), q)

    def error_against(self, target: TaskReference, q) -> np.ndarray:
        """e = x_d - x of the arm at q against ``target``."""
        if not self.orientation:
            return target.x - end_effector_position(self.arm, q)
        p, R = end_effector_pose(self.arm, q)
        return task_error(self._axes, p, R, target.x, target.rotation)
