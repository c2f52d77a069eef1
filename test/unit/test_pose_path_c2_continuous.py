"""PosePath is C²: position, velocity and acceleration continuous (at rest at every pose, from
both sides; in between second differences equal a h² to O(j h³)), and so is the reference the
controller makes of it: the points the trajectory node publishes (250 Hz and every pose),
interpolated by the quintic Hermite SampledReference, follow the path and keep their
acceleration continuous (its steps between samples h apart shrink with h, near j h)."""

import numpy as np
from pose_path_cases import LIMITS, SQUARE

from ddarm_idic.core.pose_path import PosePath
from ddarm_idic.core.reference import SampledReference

J = LIMITS["max_jerk"][0]


def test_at_rest_on_both_sides_of_every_pose():
    path = PosePath(SQUARE, **LIMITS)
    for knot in path.knot_times_ns[1:-1]:
        for t_ns in (knot - 1_000, knot, knot + 1_000):  # 1 us either side
            _, v, a = path.sample(t_ns * 1e-9)
            _, w, dw = path.sample_orientation(t_ns * 1e-9)
            assert np.linalg.norm(v) < 1e-9 and np.linalg.norm(a) < 1e-5
            assert np.linalg.norm(w) < 1e-8 and np.linalg.norm(dw) < 1e-4


def test_second_differences_are_the_acceleration():
    path = PosePath(SQUARE, **LIMITS)
    h = 1e-3
    t = np.arange(h, path.duration - h, h)
    p = np.array([path.sample(x)[0] for x in np.concatenate(([t[0] - h], t, [t[-1] + h]))])
    v = np.array([path.sample(x)[1] for x in t])
    a = np.array([path.sample(x)[2] for x in t])
    assert np.abs((p[2:] - p[:-2]) / (2 * h) - v).max() < J * h**2
    assert np.abs((p[2:] - 2 * p[1:-1] + p[:-2]) / h**2 - a).max() < J * h


def test_the_published_points_interpolated_are_c2():
    path = PosePath(SQUARE, **LIMITS)
    end = path.knot_times_ns[-1]
    times = sorted(set(list(range(0, end, 4_000_000)) + path.knot_times_ns))
    points = [path.sample(t * 1e-9) for t in times]
    ref = SampledReference([t * 1e-9 for t in times], [p[0] for p in points],
                           [p[1] for p in points], [p[2] for p in points])
    steps = []
    for h in (1e-3, 5e-4):
        t = np.arange(0.0, end * 1e-9, h)
        x, v, a = (np.array([ref.sample(s)[k] for s in t]) for k in range(3))
        assert np.abs(x - np.array([path.sample(s)[0] for s in t])).max() < 1e-7  # follows it
        dv = np.linalg.norm(np.diff(v, axis=0), axis=1).max()
        assert dv <= LIMITS["max_acceleration"][0] * h * 1.01
        steps.append(np.linalg.norm(np.diff(a, axis=0), axis=1).max())
    # the acceleration's steps shrink with h (no jump): at most the jerk limit's, give or take
    # the quintic's overshoot at a jerk switch inside a 4 ms interval
    assert steps[0] <= 1.2 * J * 1e-3 and steps[1] <= 1.2 * J * 5e-4
    assert 0.45 < steps[1] / steps[0] < 0.55
