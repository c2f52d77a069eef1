"""The trajectory node's parameters: the circle, its orientation and its sampling.

:data:`TRAJECTORY_PARAMETERS` (one Spec each) and :func:`trajectory_cross_check`. Table:
docs/nodes.md (generated).
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import (
    Spec, direction, empty_or, in_range, length, non_negative, not_empty, positive,
    unit_quaternion,
)

NODE_NAME = "trajectory"
MAX_POINTS = 100_000  # ~3 s to build in Python; 400 s of path at 250 Hz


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
)
del S


def trajectory_cross_check(values):
    """Why these values contradict each other, or None."""
    if len(values["center"]) == 2 and (list(values["normal"]) != [0.0, 0.0, 1.0]
                                       or list(values["zero_direction"]) != [1.0, 0.0, 0.0]):
        return ("a planar circle (center of 2 values) turns about +z from +x: give center 3 "
                "values (x, y, z) for a circle about normal from zero_direction")
    n = np.asarray(values["normal"], dtype=float)
    u = np.asarray(values["zero_direction"], dtype=float)
    if np.linalg.norm(np.cross(n, u)) <= 1e-9 * np.linalg.norm(n) * np.linalg.norm(u) + 1e-300:
        return "zero_direction must not be parallel to normal"
    count = values["duration"] * values["sample_rate"]
    if count > MAX_POINTS:
        return (
            f"duration * sample_rate = {count:g} points exceeds {MAX_POINTS}; "
            "lower sample_rate"
        )
    return None
