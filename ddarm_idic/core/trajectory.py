"""The paper's desired path (section 5): one turn of a circle, angle timed by a quintic.

x_d(t) = c + R [cos theta(t), sin theta(t)],   theta(t) = theta_0 + 2 pi d s(t/T),
s(u) = 10 u^3 - 15 u^4 + 6 u^5 (rest to rest: s, s', s'' are 0 at u = 0 and 1 at u = 1
for s, 0 for s', s'').

With the defaults c = (0.45, 0), R = 0.25 m, theta_0 = pi, T = 6 s, the path
starts and ends at (0.2, 0).  Direction d = +1 is counter-clockwise seen from
+z: the end-effector first moves to negative y, reaches x = 0.70 m (5 cm
behind the wall at 0.65 m) at t = T/2 and returns through positive y.
Before t = 0 and after t = T the reference holds the start/end point at rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
