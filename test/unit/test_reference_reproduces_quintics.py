"""Quintic Hermite interpolation reproduces any quintic polynomial exactly.

A degree-5 polynomial is fixed by position, velocity and acceleration at two times,
so sampling one at the points (with its exact derivatives) and interpolating must
give it back everywhere in between: an identity, independent of how the
interpolation is coded.
"""

import numpy as np
from numpy.polynomial import Polynomial

from ddarm_idic.core.reference import SampledReference


def test_interpolation_reproduces_a_quintic_in_every_segment():
    rng = np.random.default_rng(3)
    polys = [Polynomial(rng.normal(size=6)) for _ in range(2)]  # m = 2 coordinates
    times = np.array([0.0, 0.13, 0.5, 0.51, 1.2, 2.0])  # uneven spacing
    pos = np.column_stack([p(times) for p in polys])
    vel = np.column_stack([p.deriv(1)(times) for p in polys])
    acc = np.column_stack([p.deriv(2)(times) for p in polys])
    ref = SampledReference(times, pos, vel, acc)
    for t in rng.uniform(times[0], times[-1], 300):
        x, dx, ddx = ref.sample(t)
        np.testing.assert_allclose(x, [p(t) for p in polys], rtol=0, atol=1e-10)
        np.testing.assert_allclose(dx, [p.deriv(1)(t) for p in polys], rtol=0, atol=1e-9)
        np.testing.assert_allclose(ddx, [p.deriv(2)(t) for p in polys], rtol=0, atol=1e-7)


def test_arbitrary_points_are_met_with_continuous_derivatives():
    rng = np.random.default_rng(4)
    times = np.cumsum(rng.uniform(0.05, 0.3, 7))
    pos, vel, acc = (rng.normal(size=(7, 3)) for _ in range(3))
    ref = SampledReference(times, pos, vel, acc)
    eps = 1e-10  # the jerk of random data is ~1e6, so the limits are taken close
    for i in range(1, 6):  # interior knots: both neighbouring segments meet the point's values
        before = ref.sample(times[i] - eps)
        after = ref.sample(times[i] + eps)
        for got_b, got_a, want, tol in zip(before, after, (pos[i], vel[i], acc[i]), (1e-5, 1e-4, 1e-2)):
            np.testing.assert_allclose(got_b, want, atol=tol)
            np.testing.assert_allclose(got_a, want, atol=tol)
        at = ref.sample(times[i])
        np.testing.assert_allclose(at[0], pos[i], atol=1e-12)
        np.testing.assert_allclose(at[1], vel[i], atol=1e-9)
        np.testing.assert_allclose(at[2], acc[i], atol=1e-6)
