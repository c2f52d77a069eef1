"""PosePath: along a path of five poses (a square with a turn of the hand) the speed,
acceleration and jerk norms of translation and rotation, sampled at 2 kHz, stay within the
limits, and the long segments reach the speed limit (each segment is time-optimal)."""

import numpy as np
from pose_path_cases import LIMITS, SQUARE

from ddarm_idic.core.pose_path import PosePath

H = 0.0005


def test_limits_hold_and_are_reached():
    path = PosePath(SQUARE, **LIMITS)
    t = np.arange(0.0, path.duration + H, H)
    v = np.array([path.sample(x)[1] for x in t])
    a = np.array([path.sample(x)[2] for x in t])
    w = np.array([path.sample_orientation(x)[1] for x in t])
    dw = np.array([path.sample_orientation(x)[2] for x in t])
    for values, limit, reached in ((v, LIMITS["max_velocity"][0], True),
                                   (a, LIMITS["max_acceleration"][0], True),
                                   (np.diff(a, axis=0) / H, LIMITS["max_jerk"][0], True),
                                   (w, LIMITS["max_velocity"][1], False),
                                   (dw, LIMITS["max_acceleration"][1], False),
                                   (np.diff(dw, axis=0) / H, LIMITS["max_jerk"][1], False)):
        peak = np.linalg.norm(values, axis=1).max()
        assert peak <= limit * (1 + 1e-9), (peak, limit)
        if reached:
            assert peak >= limit * (1 - 1e-6), (peak, limit)
    # the turn (45 degrees with 0.1 m): the rotation is the slower part there, at its limit of
    # acceleration or the translation's; in any case it turns while it moves
    assert np.linalg.norm(w, axis=1).max() > 0.1
