"""PosePath and poses_from_flat reject bad input with a PathError that says which pose and
why: no pose at all, a flat list that is not 7 numbers per pose, non-finite numbers, a
quaternion that is not unit, two consecutive poses that are the same (also q and -q), limits
out of range."""

import math

import pytest
from pose_path_cases import DOWN, LIMITS, SQUARE

from ddarm_idic.core.pose_path import PathError, PosePath, poses_from_flat


@pytest.mark.parametrize("poses, reason", [
    ([], "at least one pose"),
    ([([0.4, 0.0, math.nan], DOWN)], "pose 0: position[2] is not finite"),
    ([SQUARE[0], ([0.4, math.inf, 0.4], DOWN)], "pose 1: position[1] is not finite"),
    ([SQUARE[0], ([0.4, 0.0, 0.4], [0.0, 0.0, 0.0, 0.0])],
     "pose 1: quaternion (x, y, z, w) is not unit"),
    ([([0.4, 0.0, 0.4], [0.0, 0.0, 0.0, 1.001])], "is not unit: |q| = 1.001"),
    ([([0.4, 0.0, 0.4], [0.0, 0.0, math.nan, 1.0])], "pose 0: quaternion (x, y, z, w)[2]"),
    ([([0.4, 0.0], DOWN)], "pose 0: position must have 3 values"),
    ([SQUARE[0], SQUARE[1], SQUARE[1]], "pose 2 is the same as pose 1"),
    ([SQUARE[0], (SQUARE[0][0], [-1.0, 0.0, 0.0, 0.0])], "pose 1 is the same as pose 0"),
    ([(1.0, 2.0, 3.0)], "pose 0 is not (position, quaternion)"),
])
def test_bad_poses(poses, reason):
    with pytest.raises(PathError) as error:
        PosePath(poses, **LIMITS)
    assert reason in str(error.value)


@pytest.mark.parametrize("values, reason", [
    ([0.4, 0.0, 0.4, 0.0, 0.0, 0.0], "7 numbers per pose"),
    ([0.4, 0.0, 0.4, 0.0, 0.0, 0.0, 1.0, 0.5], "got 8"),
    (["a"] * 7, "must be numbers"),
])
def test_bad_flat_lists(values, reason):
    with pytest.raises(PathError) as error:
        poses_from_flat(values)
    assert reason in str(error.value)


def test_flat_list_and_empty_list():
    assert poses_from_flat([]) == []
    flat = [v for position, q in SQUARE for v in list(position) + list(q)]
    assert poses_from_flat(flat) == [(list(p), list(q)) for p, q in SQUARE]


@pytest.mark.parametrize("name, value, reason", [
    ("max_velocity", (0.0, 1.0), "max velocity (translation) must be finite and in"),
    ("max_acceleration", (1.0, math.nan), "max acceleration (rotation)"),
    ("max_jerk", (10.0,), "max jerk must be two numbers"),
    ("max_velocity", (1e300, 1.0), "max velocity (translation)"),
])
def test_bad_limits(name, value, reason):
    with pytest.raises(PathError) as error:
        PosePath(SQUARE, **{**LIMITS, name: value})
    assert reason in str(error.value)
