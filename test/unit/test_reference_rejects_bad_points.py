"""Points that cannot form a reference are rejected with a reason, never interpolated."""

import math

import numpy as np
import pytest

from ddarm_idic.core.reference import ReferenceError, SampledReference

GOOD_T = [0.0, 0.1, 0.2]
GOOD_P = [[0.2, 0.0], [0.21, 0.0], [0.22, 0.0]]
ZERO = [[0.0, 0.0]] * 3


@pytest.mark.parametrize(
    "times, pos, vel, acc, reason",
    [
        ([0.0, 0.2, 0.1], GOOD_P, ZERO, ZERO, "increase strictly"),
        ([0.0, 0.1, 0.1], GOOD_P, ZERO, ZERO, "increase strictly"),
        ([-0.1, 0.1, 0.2], GOOD_P, ZERO, ZERO, "negative"),
        ([0.0, math.inf, 0.2], GOOD_P, ZERO, ZERO, "not finite"),
        (GOOD_T, [[0.2, 0.0], [math.nan, 0.0], [0.22, 0.0]], ZERO, ZERO, "position of point 1"),
        (GOOD_T, GOOD_P, [[0.0, 0.0], [0.0, 0.0], [0.0, math.inf]], ZERO, "velocity of point 2"),
        (GOOD_T, GOOD_P, ZERO, [[math.nan, 0.0], [0.0, 0.0], [0.0, 0.0]], "acceleration of point 0"),
        (GOOD_T, GOOD_P[:2], ZERO, ZERO, "shape"),
        (GOOD_T, GOOD_P, [[0.0]] * 3, ZERO, "shape"),
        ([], [], [], [], "non-empty"),
        (GOOD_T, [["a", "b"]] * 3, ZERO, ZERO, "not numbers"),
    ],
)
def test_bad_points_raise_with_the_reason(times, pos, vel, acc, reason):
    with pytest.raises(ReferenceError, match=reason):
        SampledReference(times, pos, vel, acc)


def test_the_good_points_of_the_table_are_accepted():
    ref = SampledReference(GOOD_T, GOOD_P, ZERO, ZERO)
    assert np.all(np.isfinite(np.concatenate(ref.sample(0.15))))
