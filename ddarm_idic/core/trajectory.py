"""The paper's desired path (section 5): one turn of a circle, angle timed by a quintic.

x_d(t) = c + R [cos theta(t), sin theta(t)],   theta(t) = theta_0 + 2 pi d s(t/T),
s(u) = 10 u^3 - 15 u^4 + 6 u^5 (rest to rest: s, s', s'' are 0 at u = 0 and 1 at u = 1
for s, 0 for s', s'').

With the defaults c = (0.45, 0), R = 0.25 m, theta_0 = pi, T = 6 s, the path
starts and ends at (0.2, 0).  Direction d = +1 is counter-clockwise seen from
+z: the end-effector first moves to negative y, reaches x = 0.70 m (5 cm
behind the wall at 0.65 m) at t = T/2 and returns through positive y.
Before t = 0 and after t = T the reference holds the start/end point at rest.

:class:`SpatialCircle` is the same path in any plane of the base frame (centre, normal,
radius) with a fixed or slerped orientation, for 3-D position and pose tasks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin


def quintic_rest_to_rest(u: float):
    """s(u), s'(u), s''(u) of 10u^3 - 15u^4 + 6u^5, with u clamped to [0, 1]."""
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0
    u2 = u * u
    s = u2 * u * (10.0 - 15.0 * u + 6.0 * u2)
    ds = 30.0 * u2 * (1.0 - u) ** 2
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return s, ds, dds


@dataclass(frozen=True)
class CirclePath:
    """Circle of ``radius`` about ``center``, one turn in ``duration`` seconds."""

    center: tuple = (0.45, 0.0)
    radius: float = 0.25
    duration: float = 6.0
    start_angle: float = np.pi
    direction: float = 1.0  # +1 counter-clockwise (seen from +z), -1 clockwise

    def __post_init__(self):
        if not (np.isfinite(self.radius) and self.radius > 0.0):
            raise ValueError(f"radius must be positive and finite, got {self.radius}")
        if not (np.isfinite(self.duration) and self.duration > 0.0):
            raise ValueError(f"duration must be positive and finite, got {self.duration}")
        if len(self.center) != 2 or not np.all(np.isfinite(self.center)):
            raise ValueError(f"center must be two finite numbers, got {self.center}")
        if self.direction not in (1.0, -1.0, 1, -1):
            raise ValueError(f"direction must be +1 or -1, got {self.direction}")

    def sample(self, t: float):
        """(x_d, x_d', x_d'') at time t since the start, each a 2-vector."""
        s, ds, dds = quintic_rest_to_rest(t / self.duration)
        sweep = 2.0 * np.pi * self.direction
        theta = self.start_angle + sweep * s
        dtheta = sweep * ds / self.duration
        ddtheta = sweep * dds / self.duration**2
        c, sn = np.cos(theta), np.sin(theta)
        R = self.radius
        x = np.array([self.center[0] + R * c, self.center[1] + R * sn])
        dx = np.array([-R * sn * dtheta, R * c * dtheta])
        ddx = np.array(
            [-R * c * dtheta**2 - R * sn * ddtheta, -R * sn * dtheta**2 + R * c * ddtheta]
        )
        return x, dx, ddx

    @property
    def start(self) -> np.ndarray:
        return self.sample(0.0)[0]


def _unit(vector, name):
    v = np.asarray(vector, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)) or not np.linalg.norm(v) > 0.0:
        raise ValueError(f"{name} must be a finite non-zero 3-vector, got {vector}")
    return v / np.linalg.norm(v)


def _rotation(matrix, name):
    R = np.asarray(matrix, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise ValueError(f"{name} must be a finite 3 x 3 rotation matrix")
    if not (np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0.0):
        raise ValueError(f"{name} is not a rotation matrix (R^T R = I, det R = 1)")
    return R


@dataclass(frozen=True)
class SpatialCircle:
    """The paper's path in any plane of the base frame, with an orientation: one turn of a circle,
    the angle timed by the same rest-to-rest quintic.

    p_d(t) = c + R (cos theta u + sin theta w),  theta(t) = theta_0 + 2 pi d s(t/T),

    (u, w, normal) right-handed: u is ``zero_direction`` projected on the plane (the point
    at theta = 0 is c + R u), w = normal x u; d = +1 turns counter-clockwise about ``normal``.
    Orientation: R_d = ``orientation`` fixed (``end_orientation`` None), or the slerp from
    ``orientation`` to ``end_orientation`` on the same timing law,

    R_d(t) = exp(s(t/T) [phi]x) R_0,  phi = log(R_1 R_0^T) (base frame),
    omega_d = phi s'/T,  omega_d' = phi s''/T^2

    (slerp in the base frame: the rotation axis phi is fixed in space).  Before t = 0 and
    after t = T the reference holds the start/end pose at rest, as :class:`CirclePath`.
    """

    center: tuple = (0.45, 0.0, 0.45)
    normal: tuple = (1.0, 0.0, 0.0)
    radius: float = 0.15
    duration: float = 6.0
    start_angle: float = 0.0
    direction: float = 1.0
    zero_direction: tuple = (0.0, 0.0, 1.0)
    orientation: tuple | np.ndarray = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    end_orientation: tuple | np.ndarray | None = None

    def __post_init__(self):
        if not (np.isfinite(self.radius) and self.radius > 0.0):
            raise ValueError(f"radius must be positive and finite, got {self.radius}")
        if not (np.isfinite(self.duration) and self.duration > 0.0):
            raise ValueError(f"duration must be positive and finite, got {self.duration}")
        center = np.asarray(self.center, dtype=float)
        if center.shape != (3,) or not np.all(np.isfinite(center)):
            raise ValueError(f"center must be three finite numbers, got {self.center}")
        if self.direction not in (1.0, -1.0, 1, -1):
            raise ValueError(f"direction must be +1 or -1, got {self.direction}")
        normal = _unit(self.normal, "normal")
        zero = _unit(self.zero_direction, "zero_direction")
        u = zero - (zero @ normal) * normal
        if not np.linalg.norm(u) > 1e-9:
            raise ValueError("zero_direction must not be parallel to the normal")
        u = u / np.linalg.norm(u)
        R0 = _rotation(self.orientation, "orientation")
        R1 = (R0 if self.end_orientation is None
              else _rotation(self.end_orientation, "end_orientation"))
        for name, value in (
            ("_c", center), ("_n", normal), ("_u", u), ("_w", np.cross(normal, u)), ("_R0", R0),
            ("_phi", np.zeros(3) if self.end_orientation is None
             else np.asarray(pin.log3(R1 @ R0.T), dtype=float)),
        ):
            object.__setattr__(self, name, value)

    def _angle(self, t):
        s, ds, dds = quintic_rest_to_rest(t / self.duration)
        sweep = 2.0 * np.pi * self.direction
        return (s, ds, dds, self.start_angle + sweep * s, sweep * ds / self.duration,
                sweep * dds / self.duration**2)

    def sample(self, t: float):
        """(p_d, p_d', p_d'') at time t since the start, 3-vectors in the base frame."""
        _, _, _, theta, dtheta, ddtheta = self._angle(t)
        c, sn = np.cos(theta), np.sin(theta)
        radial = c * self._u + sn * self._w  # unit vector from the centre
        tangent = -sn * self._u + c * self._w
        R = self.radius
        p = self._c + R * radial
        v = R * dtheta * tangent
        a = R * ddtheta * tangent - R * dtheta**2 * radial
        return p, v, a

    def sample_orientation(self, t: float):
        """(R_d, omega_d, omega_d') at time t: 3 x 3 rotation and base-frame angular rates."""
        s, ds, dds, *_ = self._angle(t)
        R = np.asarray(pin.exp3(s * self._phi), dtype=float) @ self._R0
        return R, self._phi * (ds / self.duration), self._phi * (dds / self.duration**2)

    def sample_pose(self, t: float):
        """(p_d, R_d, twist_d, twist_d'): position, rotation and the 6-D (v; omega), (a; omega')."""
        p, v, a = self.sample(t)
        R, w, dw = self.sample_orientation(t)
        return p, R, np.concatenate((v, w)), np.concatenate((a, dw))

    @property
    def start(self) -> np.ndarray:
        return self.sample(0.0)[0]

    @property
    def start_orientation(self) -> np.ndarray:
        return self.sample_orientation(0.0)[0]
