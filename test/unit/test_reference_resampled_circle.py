"""The paper's circle, sampled at the trajectory node's 250 Hz and interpolated, is the circle.

CirclePath gives x_d, x_d', x_d'' in closed form (section 5), so the interpolated
reference between the samples can be compared against it at arbitrary times.
"""

import numpy as np

from ddarm_idic.core.reference import SampledReference
from ddarm_idic.core.trajectory import CirclePath


def test_circle_sampled_at_250_hz_is_recovered_between_samples():
    path = CirclePath()
    times = np.arange(0.0, path.duration + 1e-12, 1.0 / 250.0)
    samples = [path.sample(t) for t in times]
    ref = SampledReference(times, *(np.array([s[j] for s in samples]) for j in range(3)))
    worst = np.zeros(3)
    for t in np.random.default_rng(5).uniform(0.0, path.duration, 1000):
        got, want = ref.sample(t), path.sample(t)
        worst = np.maximum(worst, [np.abs(g - w).max() for g, w in zip(got, want)])
    # position to ~1e-15 m, velocity ~1e-12 m/s, acceleration ~1e-9 m/s^2 (h^6 remainder)
    assert worst[0] < 1e-12
    assert worst[1] < 1e-9
    assert worst[2] < 1e-7
