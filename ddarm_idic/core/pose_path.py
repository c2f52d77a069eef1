"""A path of poses timed under speed, acceleration and jerk limits: straight lines and slerps,
rest to rest through every pose, C² (docs/equations.md, "A path of poses").

ROS-free: the trajectory node turns a ``path_poses`` parameter or a nav_msgs/Path into the
poses this module takes and samples :class:`PosePath` into /idic/reference.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
import pinocchio as pin
from ruckig import InputParameter, Ruckig, RuckigError, Trajectory

#: | |q| - 1 | allowed for a quaternion of a path (it is then normalised).
UNIT_TOLERANCE = 1e-6
#: Two consecutive poses closer than this (m, and rad) are the same pose: rejected.
SAME_POSE = 1e-9
#: Allowed range of every limit (translation m/s.., rotation rad/s..): (low, high).
LIMIT_RANGES = {"velocity": (1e-6, 100.0), "acceleration": (1e-6, 1e4), "jerk": (1e-6, 1e6)}


class PathError(ValueError):
    """The poses or limits cannot form a path (the message says which and why)."""


def finite_vector(value, size, what):
    """(array, None) of ``size`` finite numbers, or (None, reason)."""
    try:
        arr = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None, f"{what} is not {size} numbers"
    if arr.size != size:
        return None, f"{what} must have {size} values, got {arr.size}"
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        return None, f"{what}[{int(bad[0])}] is not finite ({arr[bad[0]]})"
    return arr, None


def quaternion_rotation(quaternion, tolerance: float = UNIT_TOLERANCE):
    """(R, None) of a quaternion x, y, z, w with | |q| - 1 | <= tolerance (normalised), or
    (None, reason)."""
    q, why = finite_vector(quaternion, 4, "quaternion (x, y, z, w)")
    if why:
        return None, why
    norm = math.hypot(*q)
    if not abs(norm - 1.0) <= tolerance:
        return None, f"quaternion (x, y, z, w) is not unit: |q| = {norm:.6g}"
    x, y, z, w = q / norm
    return np.asarray(pin.Quaternion(w, x, y, z).toRotationMatrix(), dtype=float), None


def check_limit_pair(name: str, value) -> str | None:
    """None if ``value`` is two finite numbers (translation, rotation) within the range of
    ``name`` (velocity, acceleration, jerk) in :data:`LIMIT_RANGES`, else the reason."""
    low, high = LIMIT_RANGES[name]
    try:
        pair = [float(v) for v in value]
    except (TypeError, ValueError):
        return f"max {name} must be two numbers (translation, rotation), got {value!r}"
    if len(pair) != 2:
        return f"max {name} must be two numbers (translation, rotation), got {len(pair)}"
    for what, v in zip(("translation", "rotation"), pair):
        if not (math.isfinite(v) and low <= v <= high):
            return f"max {name} ({what}) must be finite and in [{low:g}, {high:g}], got {v!r}"
    return None


def poses_from_flat(values) -> list:
    """[(position, quaternion), ...] from a flat list x y z qx qy qz qw per pose."""
    try:
        flat = [float(v) for v in values]
    except (TypeError, ValueError):
        raise PathError("path poses must be numbers (x y z qx qy qz qw per pose)") from None
    if len(flat) % 7:
        raise PathError(f"path poses must be 7 numbers per pose (x y z qx qy qz qw), "
                        f"got {len(flat)}")
    return [(flat[i:i + 3], flat[i + 3:i + 7]) for i in range(0, len(flat), 7)]


class PosePath:
    """p_d(t), R_d(t) and their rates through ``poses`` (module docstring).

    ``poses``: at least one (position (3), quaternion x, y, z, w) in the base frame;
    ``max_velocity``, ``max_acceleration``, ``max_jerk``: (translation, rotation) norm limits.
    Every segment i -> i + 1 is p_i + s (p_i+1 - p_i), exp(s [phi_i]x) R_i with phi_i =
    log(R_i+1 R_i^T) (the short way), s(t) the time-optimal jerk-limited rest-to-rest motion
    from 0 to 1 (ruckig).  Segments start on whole ns (:attr:`knot_times_ns`); before 0 and
    after :attr:`duration` the path holds its first and last pose at rest.
    Raises :class:`PathError` naming the pose and the reason.
    """

    def __init__(self, poses, max_velocity, max_acceleration, max_jerk):
        for name, value in (("velocity", max_velocity), ("acceleration", max_acceleration),
                            ("jerk", max_jerk)):
            why = check_limit_pair(name, value)
            if why:
                raise PathError(why)
        poses = list(poses)
        if not poses:
            raise PathError("a path needs at least one pose (got none)")
        positions, rotations = [], []
        for i, pose in enumerate(poses):
            try:
                position, quaternion = pose
            except (TypeError, ValueError):
                raise PathError(f"pose {i} is not (position, quaternion)") from None
            p, why = finite_vector(position, 3, "position")
            if why:
                raise PathError(f"pose {i}: {why}")
            R, why = quaternion_rotation(quaternion)
            if why:
                raise PathError(f"pose {i}: {why}")
            positions.append(p)
            rotations.append(R)
        self.positions = np.array(positions)
        self.rotations = np.array(rotations)
        limits = [(float(v[0]), float(v[1])) for v in (max_velocity, max_acceleration, max_jerk)]
        self._steps, self._phis, self._segments = [], [], []
        knots = [0]
        ruckig, inp = Ruckig(1), InputParameter(1)
        for i in range(len(poses) - 1):
            step = self.positions[i + 1] - self.positions[i]
            phi = np.asarray(pin.log3(self.rotations[i + 1] @ self.rotations[i].T), dtype=float)
            lengths = (float(np.linalg.norm(step)), float(np.linalg.norm(phi)))
            if max(lengths) <= SAME_POSE:
                raise PathError(f"pose {i + 1} is the same as pose {i} (a path moves between "
                                "consecutive poses)")
            # s' <= v_t / |dp| and v_r / |phi| (those not zero), and so on for s'', s'''
            bounds = [min(lim[g] / lengths[g] for g in (0, 1) if lengths[g] > 0.0)
                      for lim in limits]
            inp.current_position = inp.current_velocity = inp.current_acceleration = [0.0]
            inp.target_position, inp.target_velocity, inp.target_acceleration = [1.0], [0.0], [0.0]
            inp.max_velocity, inp.max_acceleration, inp.max_jerk = ([b] for b in bounds)
            trajectory = Trajectory(1)
            try:
                result = ruckig.calculate(inp, trajectory)
            except (RuckigError, ValueError, RuntimeError) as exc:
                raise PathError(f"segment {i} -> {i + 1}: ruckig: {exc}") from None
            if int(result) < 0 or not math.isfinite(trajectory.duration):
                raise PathError(f"segment {i} -> {i + 1}: ruckig: {result}")
            self._steps.append(step)
            self._phis.append(phi)
            self._segments.append(trajectory)
            knots.append(knots[-1] + math.ceil(trajectory.duration * 1e9))
        self.knot_times_ns = knots
        self._knots_s = [k * 1e-9 for k in knots]
        self._zero = np.zeros(3)

    @property
    def duration(self) -> float:
        """s from the first pose to the last (0 for a single pose)."""
        return self._knots_s[-1]

    @property
    def start(self) -> np.ndarray:
        return self.positions[0].copy()

    @property
    def start_orientation(self) -> np.ndarray:
        return self.rotations[0].copy()

    def _segment(self, t: float):
        """(i, s, s', s'') at t; i = -1 before the start, i = the last pose index at the end."""
        knots = self._knots_s
        if not t > 0.0:
            return 0, 0.0, 0.0, 0.0
        if t >= knots[-1]:
            return len(knots) - 1, 0.0, 0.0, 0.0
        i = bisect.bisect_right(knots, t) - 1
        trajectory = self._segments[i]
        tau = t - knots[i]
        if tau >= trajectory.duration:
            return i + 1, 0.0, 0.0, 0.0  # the end of the segment: the next pose, at rest
        (s,), (ds,), (dds,) = trajectory.at_time(tau)
        return i, s, ds, dds

    def sample(self, t: float):
        """(p_d, p_d', p_d'') at t s since the start, base frame."""
        i, s, ds, dds = self._segment(t)
        if s == 0.0 and ds == 0.0 and dds == 0.0:
            return self.positions[i].copy(), self._zero.copy(), self._zero.copy()
        step = self._steps[i]
        return self.positions[i] + s * step, ds * step, dds * step

    def sample_orientation(self, t: float):
        """(R_d, omega_d, omega_d') at t: about the segment's fixed axis, omega = s' phi."""
        i, s, ds, dds = self._segment(t)
        if s == 0.0 and ds == 0.0 and dds == 0.0:
            return self.rotations[i].copy(), self._zero.copy(), self._zero.copy()
        phi = self._phis[i]
        return np.asarray(pin.exp3(s * phi), dtype=float) @ self.rotations[i], ds * phi, dds * phi

    def sample_pose(self, t: float):
        """(p_d, R_d, twist_d, twist_d'), as :class:`~ddarm_idic.core.trajectory.SpatialCircle`."""
        p, v, a = self.sample(t)
        R, w, dw = self.sample_orientation(t)
        return p, R, np.concatenate((v, w)), np.concatenate((a, dw))
