"""Before the first point the reference holds it at rest, after the last point it holds that."""

import numpy as np

from ddarm_idic.core.reference import SampledReference


def _ref():
    times = [0.5, 1.0, 2.0]  # the first point is 0.5 s after the start time
    pos = [[0.2, 0.0], [0.3, 0.1], [0.4, -0.1]]
    vel = [[1.0, 1.0], [0.5, 0.0], [2.0, 3.0]]  # moving at both ends: holding must stop it
    acc = [[1.0, 0.0], [0.0, 0.0], [4.0, 5.0]]
    return SampledReference(times, pos, vel, acc)


def test_before_the_first_point_the_first_position_is_held_at_rest():
    ref = _ref()
    for t in (-3.0, 0.0, 0.4999, float("nan")):
        x, dx, ddx = ref.sample(t)
        np.testing.assert_array_equal(x, [0.2, 0.0])
        np.testing.assert_array_equal(dx, [0.0, 0.0])
        np.testing.assert_array_equal(ddx, [0.0, 0.0])


def test_after_the_last_point_the_last_position_is_held_at_rest():
    ref = _ref()
    for t in (2.0, 2.001, 1e9):
        x, dx, ddx = ref.sample(t)
        np.testing.assert_array_equal(x, [0.4, -0.1])
        np.testing.assert_array_equal(dx, [0.0, 0.0])
        np.testing.assert_array_equal(ddx, [0.0, 0.0])


def test_a_single_point_is_held_at_all_times():
    ref = SampledReference([0.0], [[0.1, 0.2]], [[0.0, 0.0]], [[0.0, 0.0]])
    for t in (-1.0, 0.0, 5.0):
        x, dx, _ = ref.sample(t)
        np.testing.assert_array_equal(x, [0.1, 0.2])
        np.testing.assert_array_equal(dx, [0.0, 0.0])


def test_samples_are_independent_copies():
    ref = _ref()
    x, _, _ = ref.sample(3.0)
    x[0] = 99.0
    assert ref.sample(3.0)[0][0] == 0.4
