"""Cases of the robust options' closed-loop tests (no tests here): the settings they run with,
the Panda's hand-down 6-D manipulability optimum, a tool, and a target that goes out of reach
and comes back (:class:`Excursion`).  docs/equations.md has the figures.
"""

from __future__ import annotations

import functools

import numpy as np

from ddarm_idic.core.initial import initial_configuration
from ddarm_idic.core.payload import Payload
from ddarm_idic.core.robots import PANDA_READY, load_named_arm
from ddarm_idic.core.scenario import panda_path, task_reference

#: The settings docs/equations.md recommends (and these tests run with).
SINGULAR_THRESHOLD = 0.2  # m: below the paper circle's sigma_min (0.224) and the Panda's (0.31)
NULL_RAMP_TIME = 1.0  # s
NULL_SPEED_LIMIT = 2.0  # rad/s
#: A tool of 1.5 kg, its centre of mass 5 cm beyond the TCP on its axis (a cylinder r 4 cm, 10 cm).
TOOL = Payload(1.5, (0.0, 0.0, 0.05), (0.0019, 0.0019, 0.0012, 0.0, 0.0, 0.0))


@functools.lru_cache(maxsize=1)
def panda_hand_down_6d_optimum() -> tuple:
    """q at the Panda circle's start (the hand pointing down) where the 6-D (pose task)
    manipulability is at its null-space optimum, searched from Franka's ready posture."""
    pose = load_named_arm("panda", "pose")
    start = task_reference(pose, panda_path(), 0.0)
    return tuple(initial_configuration(pose, x0=start.x, seed=PANDA_READY, step=0.5,
                                       rotation=start.rotation))


def quintic(u):
    """(s, s', s'') of 10u^3 - 15u^4 + 6u^5 on [0, 1] (held outside), derivatives in u."""
    u = min(max(u, 0.0), 1.0)
    return (u ** 3 * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) ** 2,
            60 * u * (1 - u) * (1 - 2 * u))


class Excursion:
    """A path (``base``: a SpatialCircle or a planar CirclePath) whose target leaves it for the
    point ``far`` and comes back: x_d = x_base + b(t) (far - x_base), b rising 0 -> 1 over
    [t_out, t_out + T] (quintic), held at 1 for ``hold`` s, falling back over the next T s.
    Samples like a SpatialCircle (``sample_pose``); the orientation is the base's."""

    def __init__(self, base, far, t_out=0.5, T=2.0, hold=1.0):
        self.base, self.far = base, np.asarray(far, dtype=float)
        self.t_out, self.T = t_out, T
        self.t_back = t_out + T + hold
        self.returned = self.t_back + T  # the target is on the base path again from here
        self.duration = base.duration

    def bump(self, t):
        rising = t < self.t_back
        b, db, ddb = quintic((t - (self.t_out if rising else self.t_back)) / self.T)
        if not rising:
            b, db, ddb = 1.0 - b, -db, -ddb
        return b, db / self.T, ddb / self.T ** 2

    def base_pose(self, t):
        if hasattr(self.base, "sample_pose"):
            return self.base.sample_pose(t)
        x, v, a = self.base.sample(t)
        zero = np.zeros(4)
        return (np.array([x[0], x[1], 0.0]), np.eye(3), np.concatenate((v, zero)),
                np.concatenate((a, zero)))

    def sample_pose(self, t):
        p, R, twist, rate = self.base_pose(t)
        b, db, ddb = self.bump(t)
        d, dv, da = self.far - p, -twist[:3], -rate[:3]
        position = p + b * d
        velocity = twist[:3] + db * d + b * dv
        acceleration = rate[:3] + ddb * d + 2.0 * db * dv + b * da
        return (position, R, np.concatenate((velocity, twist[3:])),
                np.concatenate((acceleration, rate[3:])))
