"""The desired path of section 5: one turn of the circle of radius 0.25 m about (0.45, 0) in 6 s.

* starts and ends at (0.2, 0) at rest (x_d' = x_d'' = 0 at t = 0 and T) and
  holds still outside [0, T];
* every sample lies on the circle;
* x_d' and x_d'' equal central time differences of x_d and x_d';
* direction as documented: counter-clockwise seen from +z, i.e. first towards
  negative y, through x = 0.70 m (5 cm behind the wall) at T/2; ``direction=-1``
  is the mirror image.
"""

import numpy as np
import pytest

from ddarm_idic.core.trajectory import CirclePath

PATH = CirclePath()
CENTER = np.array([0.45, 0.0])
START = np.array([0.2, 0.0])


def test_starts_and_ends_at_rest_at_the_start_point():
    for t in (0.0, 6.0, -1.0, 7.5):
        x, dx, ddx = PATH.sample(t)
        np.testing.assert_allclose(x, START, atol=1e-12)
        np.testing.assert_array_equal(dx, 0.0)
        np.testing.assert_allclose(ddx, 0.0, atol=1e-12)
    np.testing.assert_allclose(PATH.start, START, atol=1e-12)


@pytest.mark.parametrize("t", np.linspace(0.05, 5.95, 23))
def test_on_the_circle_and_derivatives_match_time_differences(t):
    x, dx, ddx = PATH.sample(t)
    assert np.linalg.norm(x - CENTER) == pytest.approx(0.25, abs=1e-12)
    h = 1e-5
    x_p, dx_p, _ = PATH.sample(t + h)
    x_m, dx_m, _ = PATH.sample(t - h)
    np.testing.assert_allclose(dx, (x_p - x_m) / (2 * h), rtol=0, atol=1e-7)
    np.testing.assert_allclose(ddx, (dx_p - dx_m) / (2 * h), rtol=0, atol=1e-6)


def test_direction_counter_clockwise_through_the_wall_side_at_half_time():
    ts = np.linspace(0.01, 5.99, 300)
    samples = [PATH.sample(t) for t in ts]
    # counter-clockwise: (x - c) x x' > 0 (z component of the cross product)
    cross = [(x - CENTER)[0] * dx[1] - (x - CENTER)[1] * dx[0] for x, dx, _ in samples]
    assert min(cross) > 0.0
    ys = np.array([x[1] for x, _, _ in samples])
    assert np.all(ys[ts < 3.0] < 0.0) and np.all(ys[ts > 3.0] > 0.0)
    x_half, dx_half, _ = PATH.sample(3.0)
    np.testing.assert_allclose(x_half, [0.70, 0.0], atol=1e-12)
    assert dx_half[1] > 0.0  # moving up (+y) at the deepest point
    clockwise = CirclePath(direction=-1)
    for t in ts[::30]:
        x, dx, _ = PATH.sample(t)
        xc, dxc, _ = clockwise.sample(t)
        np.testing.assert_allclose(xc, [x[0], -x[1]], atol=1e-12)
        np.testing.assert_allclose(dxc, [dx[0], -dx[1]], atol=1e-12)
