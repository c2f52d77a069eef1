"""The trajectory node's parameters: the circle, its orientation, a path of poses, the sampling.

:data:`TRAJECTORY_PARAMETERS` (one Spec each) and :func:`trajectory_cross_check`. Table:
docs/nodes.md (generated).
"""

from __future__ import annotations

import math

import numpy as np

from ddarm_idic.core.pose_path import PathError, PosePath, check_limit_pair, poses_from_flat

from .parameters import (
    Spec, direction, empty_or, in_range, length, non_negative, not_empty, one_of, positive,
    unit_quaternion,
)

NODE_NAME = "trajectory"
MAX_POINTS = 100_000  # ~3 s to build in Python; 400 s of path at 250 Hz
PATHS = ("circle", "poses")
PATH_LIMITS = ("path_max_velocity", "path_max_acceleration", "path_max_jerk")


def pose_path(poses, values) -> PosePath:
    """The PosePath of ``poses`` under the path limits in ``values`` (PathError if bad)."""
    return PosePath(poses, *(values[name] for name in PATH_LIMITS))


def _flat_poses(value):
    """Check of path_poses: 7 numbers per pose (the poses themselves: in the cross-check)."""
    try:
        poses_from_flat(value)
    except PathError as exc:
        return str(exc)
    return None


def _limits(name):
    return lambda value: check_limit_pair(name, value)


def _center(value):
    # bounded: beyond them the path is meaningless (1e300 rad has no phase left)
    return length(2 if len(value) == 2 else 3, in_range(-1000.0, 1000.0))(value)


S = Spec
TRAJECTORY_PARAMETERS = (
    S("frame_id", "base_link", "frame the path points are expressed in (not empty)", not_empty),
    S("center", [0.45, 0.0], "circle centre in m, each in [-1000, 1000]: (x, y), the paper's "
      "planar circle (z = 0, about +z from +x), or (x, y, z), a circle in the plane of normal",
      _center),
    S("normal", [0.0, 0.0, 1.0], "3-D circle (center of 3 values): the normal of its plane (base "
      "frame, not zero; must stay +z for a planar center; the turn is counter-clockwise about it "
      "unless clockwise)", direction(1000.0)),
    S("zero_direction", [1.0, 0.0, 0.0], "3-D circle: the direction (projected on the plane, not "
      "parallel to normal) of angle 0 from the centre; start_angle is measured from it about "
      "normal", direction(1000.0)),
    S("orientation", [0.0, 0.0, 0.0, 1.0], "R_d at the start, a unit quaternion (x, y, z, w) in "
      "the base frame; fixed all along unless end_orientation is given", unit_quaternion),
    S("end_orientation", [], "R_d at the end (unit quaternion x, y, z, w): the orientation is "
      "slerped from orientation to it on the path's timing law; empty: fixed",
      empty_or(unit_quaternion), type="double_array"),
    S("radius", 0.25, "circle radius in m, > 0", positive, range=(1e-6, 100.0)),
    S("duration", 6.0, "s for one turn (quintic rest-to-rest timing)", positive,
      range=(1e-3, 1e5)),
    S("start_angle", math.pi, "angle of the start point about the centre (rad), [-1000, 1000]",
      in_range(-1000.0, 1000.0)),
    S("clockwise", False, "direction of the turn: seen from +z (from the tip of normal for a "
      "3-D circle)"),
    S("start_delay", 0.5, "s from a (re)start to the path's start time, >= 0 (a change counts "
      "from the next restart)", non_negative, range=(0.0, 1e5)),
    S("sample_rate", 250.0, f"Hz of the points in /idic/reference; at most {MAX_POINTS} points "
      "per path (duration * sample_rate)", positive, range=(1e-3, 1e5)),
    S("path", "circle", "what is published: circle (the circle above) | poses (path_poses); a "
      "nav_msgs/Path on ~/path replaces either until path or path_poses is set again",
      one_of(PATHS), constraints=" | ".join(PATHS)),
    S("path_poses", [], "path: poses: x y z qx qy qz qw per pose (base frame, unit quaternions "
      "within 1e-6, no two consecutive alike), passed through at rest one after the other",
      _flat_poses, type="double_array"),
    S("path_max_velocity", [0.2, 0.8], "path of poses: speed limits, translation (m/s) and "
      "rotation (rad/s), each in [1e-6, 100]", _limits("velocity")),
    S("path_max_acceleration", [1.0, 3.0], "path of poses: acceleration limits (m/s^2, "
      "rad/s^2), each in [1e-6, 1e4]", _limits("acceleration")),
    S("path_max_jerk", [10.0, 30.0], "path of poses: jerk limits (m/s^3, rad/s^3), each in "
      "[1e-6, 1e6]", _limits("jerk")),
)
del S


def trajectory_cross_check(values, message_poses=None):
    """Why these values contradict each other, or None; ``message_poses``: the poses of a
    ~/path being followed (timed with these values too)."""
    if values["path"] == "poses" and not len(values["path_poses"]):
        return "path: poses needs path_poses (x y z qx qy qz qw per pose)"
    # the path of poses of the parameters and a ~/path being followed, with these values
    for name, poses in (("path_poses", values["path_poses"]), ("~/path", message_poses)):
        if poses is None or not len(poses):
            continue
        try:
            path = pose_path(poses_from_flat(poses) if name == "path_poses" else poses, values)
        except PathError as exc:
            return f"{name}: {exc}"
        count = path.duration * values["sample_rate"]
        if count > MAX_POINTS:
            return (f"{name}: the path takes {path.duration:g} s, {count:g} points at "
                    f"sample_rate exceed {MAX_POINTS}: raise its limits or lower sample_rate")
    if len(values["center"]) == 2 and (list(values["normal"]) != [0.0, 0.0, 1.0]
                                       or list(values["zero_direction"]) != [1.0, 0.0, 0.0]):
        return ("a planar circle (center of 2 values) turns about +z from +x: give center 3 "
                "values (x, y, z) for a circle about normal from zero_direction")
    n = np.asarray(values["normal"], dtype=float)
    u = np.asarray(values["zero_direction"], dtype=float)
    if np.linalg.norm(np.cross(n, u)) <= 1e-9 * np.linalg.norm(n) * np.linalg.norm(u) + 1e-300:
        return "zero_direction must not be parallel to normal"
    count = values["duration"] * values["sample_rate"]
    if values["path"] == "circle" and count > MAX_POINTS:
        return (
            f"duration * sample_rate = {count:g} points exceeds {MAX_POINTS}; "
            "lower sample_rate"
        )
    return None
