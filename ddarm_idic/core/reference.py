"""A task-space reference given as sampled points, interpolated with quintic Hermite segments.

The controller receives the desired path x_d(t) (eqs. 20-21 need x_d, x_d', x_d'') as
a list of points: times t_i (seconds since the path's start time), positions p_i,
velocities v_i and accelerations a_i.  Between two points the reference is the
unique quintic polynomial that matches position, velocity and acceleration at both
ends (quintic Hermite interpolation), so x_d, x_d' and x_d'' are continuous at the
points and any quintic (for example the paper's rest-to-rest timing law over one
segment) is reproduced exactly.

Before the first point's time the reference holds the first position at rest
(x_d' = x_d'' = 0), after the last point's time it holds the last position at rest.

ROS-free: the controller node converts a trajectory_msgs/MultiDOFJointTrajectory into
the arrays this module takes.
"""

from __future__ import annotations

import bisect

import numpy as np


class ReferenceError(ValueError):
    """The points cannot form a reference (shapes, ordering of times, non-finite values)."""


class SampledReference:
    """x_d(t), x_d'(t), x_d''(t) from points (t_i, p_i, v_i, a_i), quintic Hermite in between.

    Parameters
    ----------
    times:
        (K,) seconds since the start time, K >= 1, finite, >= 0, strictly increasing.
    positions, velocities, accelerations:
        (K, m) arrays (a (K,) array is read as m = 1), all finite.

    Raises :class:`ReferenceError` with the reason when the points are not valid.
    """

    def __init__(self, times, positions, velocities, accelerations):
        t = _as_array(times, "times")
        if t.ndim != 1 or t.size == 0:
            raise ReferenceError(f"times must be a non-empty 1-D array, got shape {t.shape}")
        k = t.size
        p = _points(positions, "positions", k)
        m = p.shape[1]
        v = _points(velocities, "velocities", k, m)
        a = _points(accelerations, "accelerations", k, m)
        if not np.all(np.isfinite(t)):
            raise ReferenceError(f"time of point {_first_bad(t)} is not finite")
        if t[0] < 0.0:
            raise ReferenceError(f"time of point 0 is negative ({t[0]} s)")
        steps = np.diff(t)
        if np.any(steps <= 0.0):
            i = int(np.flatnonzero(steps <= 0.0)[0])
            raise ReferenceError(
                f"times must increase strictly: point {i + 1} at {t[i + 1]} s "
                f"is not after point {i} at {t[i]} s"
            )
        for name, values in (("position", p), ("velocity", v), ("acceleration", a)):
            bad = ~np.all(np.isfinite(values), axis=1)
            if np.any(bad):
                raise ReferenceError(f"{name} of point {int(np.flatnonzero(bad)[0])} is not finite")
        self.times = t
        self.positions = p
        self.velocities = v
        self.accelerations = a
        self._times_list = t.tolist()
        self._coefficients = _quintic_coefficients(t, p, v, a)  # (K-1, 6, m)
        self._zero = np.zeros(m)

    @property
    def m(self) -> int:
        """Dimension of the task (number of coordinates per point)."""
        return self.positions.shape[1]

    @property
    def duration(self) -> float:
        """Time of the last point (s since the start time)."""
        return float(self.times[-1])

    def sample(self, t: float):
        """(x_d, x_d', x_d'') at time ``t`` (s since the start time), each an m-vector (new arrays).

        t before the first point: the first position at rest; t at or after the last
        point: the last position at rest; otherwise the quintic of the segment that
        contains t.
        """
        times = self._times_list
        if not t > times[0]:  # also catches NaN: hold the first point
            if t == times[0] and len(times) > 1:
                i = 0
            else:
                return self.positions[0].copy(), self._zero.copy(), self._zero.copy()
        elif t >= times[-1]:
            return self.positions[-1].copy(), self._zero.copy(), self._zero.copy()
        else:
            i = bisect.bisect_right(times, t) - 1
        h = times[i + 1] - times[i]
        u = (t - times[i]) / h
        u2 = u * u
        u3 = u2 * u
        # rows: d^k/dt^k of [1, u, u^2, u^3, u^4, u^5] for k = 0, 1, 2 (one matrix product)
        powers = np.array(
            (
                (1.0, u, u2, u3, u3 * u, u3 * u2),
                (0.0, 1.0 / h, 2.0 * u / h, 3.0 * u2 / h, 4.0 * u3 / h, 5.0 * u3 * u / h),
                (0.0, 0.0, 2.0 / (h * h), 6.0 * u / (h * h), 12.0 * u2 / (h * h),
                 20.0 * u3 / (h * h)),
            )
        )
        x, dx, ddx = powers @ self._coefficients[i]
        return x, dx, ddx


def _as_array(values, name) -> np.ndarray:
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ReferenceError(f"{name} are not numbers: {exc}") from None


def _points(values, name, k, m=None) -> np.ndarray:
    arr = _as_array(values, name)
    if arr.ndim == 1 and arr.size == k:
        arr = arr.reshape(k, 1)
    if arr.ndim != 2 or arr.shape[0] != k or arr.shape[1] == 0:
        raise ReferenceError(f"{name} must have shape ({k}, m) for {k} times, got {arr.shape}")
    if m is not None and arr.shape[1] != m:
        raise ReferenceError(f"{name} must have shape ({k}, {m}), got {arr.shape}")
    return arr


def _first_bad(t) -> int:
    return int(np.flatnonzero(~np.isfinite(t))[0])


def _quintic_coefficients(t, p, v, a) -> np.ndarray:
    """Coefficients c_0..c_5 (in u = (t - t_i) / h, h = t_{i+1} - t_i) of every segment.

    x(u) = sum_j c_j u^j with x(0) = p_i, x'(0) = h v_i, x''(0) = h^2 a_i and the same
    at u = 1 with point i + 1 (derivatives in u; d/dt = (1/h) d/du).
    """
    if t.size < 2:
        return np.empty((0, 6, p.shape[1]))
    h = np.diff(t)[:, None]
    p0, p1 = p[:-1], p[1:]
    v0, v1 = h * v[:-1], h * v[1:]
    a0, a1 = h * h * a[:-1], h * h * a[1:]
    dp = p1 - p0
    c3 = 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1
    c4 = -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1
    c5 = 6.0 * dp - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1
    return np.stack((p0, v0, 0.5 * a0, c3, c4, c5), axis=1)
