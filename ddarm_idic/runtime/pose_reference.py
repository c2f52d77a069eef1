"""A sampled orientation (and pose) reference: R_d(t), omega_d(t), omega_d'(t) between points.

The reference message carries, at every point t_i, a rotation R_i, the base-frame angular
velocity omega_i and its rate alpha_i (``docs/nodes.md``).  Between two points the rotation is

    R_d(t) = exp([phi(t)]x) R_i,   phi a quintic in t with phi(t_i) = 0,
                                   phi(t_i+1) = log(R_i+1 R_i^T)

(base-frame increments, so omega_d = J_l(phi) phi' with J_l the left Jacobian of SO(3)).
The quintic matches the angular velocity and acceleration at both ends:

    phi'(t_i) = omega_i,  phi''(t_i) = alpha_i        (J_l(0) = I, (d/dt J_l) phi' = 0 there)
    phi'(t_i+1) = J_l(phi_1)^-1 omega_i+1,
    phi''(t_i+1) = J_l(phi_1)^-1 (alpha_i+1 - (d/dt J_l) phi'(t_i+1))

so R_d, omega_d and omega_d' are continuous at the points and exact there; in between,
omega_d = J_l(phi) phi' and omega_d' = J_l(phi) phi'' + (d/dt J_l) phi'.  This is the
rotation analogue of :class:`ddarm_idic.core.reference.SampledReference` (quintic Hermite).
Before the first point the first rotation is held at rest, at or after the last the last.

:func:`left_jacobian` and :func:`left_jacobian_rate` are the SO(3) pieces, also used to
express a pose target in rotation-vector coordinates about an anchor
(:mod:`.task_targets`).  ROS-free.
"""

from __future__ import annotations

import bisect

import numpy as np
import pinocchio as pin

from ddarm_idic.core.reference import ReferenceError, SampledReference

from .reference_joiner import quintic_coefficients

#: |R^T R - I| and |det R - 1| allowed for a rotation of a reference point.
ROTATION_TOLERANCE = 1e-6
_STEP = 1e-6  # rad: step of the central difference of J_l along a direction


def left_jacobian(phi) -> np.ndarray:
    """J_l(phi): d/dt exp([phi]x) = [J_l(phi) phi']x exp([phi]x) (base-frame angular velocity).
    J_l(phi) = J_r(-phi), Pinocchio's Jexp3 being the right Jacobian J_r."""
    return np.asarray(pin.Jexp3(-np.asarray(phi, dtype=float)), dtype=float)


def left_jacobian_rate(phi, dphi) -> np.ndarray:
    """(d/dt J_l(phi)) phi' along phi' (central difference of J_l, step 1e-6 rad)."""
    dphi = np.asarray(dphi, dtype=float)
    norm = float(np.linalg.norm(dphi))
    if norm == 0.0:
        return np.zeros(3)
    h = _STEP / norm
    phi = np.asarray(phi, dtype=float)
    dJ = (left_jacobian(phi + h * dphi) - left_jacobian(phi - h * dphi)) / (2.0 * h)
    return dJ @ dphi


def rotation_vector_rates(phi, omega, alpha):
    """(phi', phi'') of R = exp([phi]x) R_a for the base-frame omega, omega' of R."""
    J = left_jacobian(phi)
    dphi = np.linalg.solve(J, omega)
    ddphi = np.linalg.solve(J, np.asarray(alpha, dtype=float) - left_jacobian_rate(phi, dphi))
    return dphi, ddphi


def angular_rates(phi, dphi, ddphi):
    """(omega, omega') of R = exp([phi]x) R_a (inverse of :func:`rotation_vector_rates`)."""
    J = left_jacobian(phi)
    return J @ dphi, J @ ddphi + left_jacobian_rate(phi, dphi)


def check_rotation(R, what: str) -> np.ndarray:
    """R as a 3 x 3 array; ReferenceError unless a finite rotation matrix."""
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise ReferenceError(f"{what} is not a finite 3 x 3 rotation")
    if (np.abs(R.T @ R - np.eye(3)).max() > ROTATION_TOLERANCE
            or abs(np.linalg.det(R) - 1.0) > ROTATION_TOLERANCE):
        raise ReferenceError(f"{what} is not a rotation (R^T R = I, det R = 1)")
    return R


class SampledRotation:
    """R_d(t), omega_d(t), omega_d'(t) from points (t_i, R_i, omega_i, alpha_i); module docstring.

    ``times`` (K,) as :class:`~ddarm_idic.core.reference.SampledReference`; ``rotations``
    (K, 3, 3); ``angular_velocities``, ``angular_accelerations`` (K, 3), base frame.
    ReferenceError with the reason for invalid points.
    """

    def __init__(self, times, rotations, angular_velocities, angular_accelerations):
        # the times and rates are validated by SampledReference (the same rules)
        self._check = SampledReference(times, angular_velocities, angular_velocities,
                                       angular_accelerations)
        t = self._check.times
        w = self._check.velocities
        al = self._check.accelerations
        if w.shape[1] != 3:
            raise ReferenceError(f"angular velocities must have 3 components, got {w.shape[1]}")
        R = np.asarray(rotations, dtype=float)
        if R.shape != (t.size, 3, 3):
            raise ReferenceError(f"rotations must have shape ({t.size}, 3, 3), got {R.shape}")
        for i in range(t.size):
            check_rotation(R[i], f"rotation of point {i}")
        self.times, self.rotations = t, R
        self._times_list = t.tolist()
        K = t.size
        if K > 1:
            phi1 = np.array([np.asarray(pin.log3(R[i + 1] @ R[i].T), dtype=float)
                             for i in range(K - 1)])
            rates = [rotation_vector_rates(phi1[i], w[i + 1], al[i + 1]) for i in range(K - 1)]
            v1 = np.array([r[0] for r in rates])
            a1 = np.array([r[1] for r in rates])
            self._c = quintic_coefficients(np.diff(t), (np.zeros((K - 1, 3)), w[:-1], al[:-1]),
                                           (phi1, v1, a1))
        self._zero = np.zeros(3)

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def sample(self, t: float):
        """(R_d, omega_d, omega_d') at ``t`` s since the start time (new arrays)."""
        times = self._times_list
        if not t > times[0]:
            if t == times[0] and len(times) > 1:
                i = 0
            else:
                return self.rotations[0].copy(), self._zero.copy(), self._zero.copy()
        elif t >= times[-1]:
            return self.rotations[-1].copy(), self._zero.copy(), self._zero.copy()
        else:
            i = bisect.bisect_right(times, t) - 1
        h = times[i + 1] - times[i]
        u = (t - times[i]) / h
        c = self._c[i]
        phi = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))))
        dphi = (c[1] + u * (2 * c[2] + u * (3 * c[3] + u * (4 * c[4] + u * 5 * c[5])))) / h
        ddphi = (2 * c[2] + u * (6 * c[3] + u * (12 * c[4] + u * 20 * c[5]))) / (h * h)
        omega, alpha = angular_rates(phi, dphi, ddphi)
        return np.asarray(pin.exp3(phi), dtype=float) @ self.rotations[i], omega, alpha


class PoseReference:
    """The reference of a task with orientation rows: the position rows (a SampledReference of
    the task's position rows, possibly none) and the full orientation (a SampledRotation)."""

    def __init__(self, position: SampledReference | None, rotation: SampledRotation, m: int):
        self.position = position
        self.rotation = rotation
        self.m = m
        self.times = rotation.times
        self._none = np.zeros(0)

    @property
    def duration(self) -> float:
        return self.rotation.duration

    def sample_pose(self, t: float):
        """(p_d, v_d, a_d) of the position rows and (R_d, omega_d, omega_d') at ``t``."""
        if self.position is None:
            p = v = a = self._none
        else:
            p, v, a = self.position.sample(t)
        R, w, dw = self.rotation.sample(t)
        return p, v, a, R, w, dw
