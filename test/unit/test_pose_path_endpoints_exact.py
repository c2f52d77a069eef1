"""PosePath passes exactly through every pose: at t = 0, at every pose's time (the knots, whole
ns) and at the end the position is the pose's own and the rotation its quaternion's matrix,
at rest; before 0 and after the end the first and the last pose are held.  One pose alone is a
path of duration 0."""

import numpy as np
import pinocchio as pin
from pose_path_cases import LIMITS, SQUARE

from ddarm_idic.core.pose_path import PosePath


def matrix(q):
    x, y, z, w = q
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def test_every_pose_exactly_at_its_knot():
    path = PosePath(SQUARE, **LIMITS)
    assert len(path.knot_times_ns) == len(SQUARE) and path.knot_times_ns[0] == 0
    assert all(isinstance(k, int) for k in path.knot_times_ns)
    for (position, q), t_ns in zip(SQUARE, path.knot_times_ns):
        p, v, a = path.sample(t_ns * 1e-9)
        R, w, dw = path.sample_orientation(t_ns * 1e-9)
        assert np.array_equal(p, position), (t_ns, p, position)
        assert np.array_equal(R, matrix(q))
        assert not np.any(v) and not np.any(a) and not np.any(w) and not np.any(dw)
    for t, (position, q) in ((-1.0, SQUARE[0]), (path.duration + 5.0, SQUARE[-1])):
        p, v, _ = path.sample(t)
        assert np.array_equal(p, position) and not np.any(v)
        assert np.array_equal(path.sample_orientation(t)[0], matrix(q))
    # between two poses it is on the segment and turns about the one axis log(R1 R0^T)
    t_mid = 0.5 * (path.knot_times_ns[1] + path.knot_times_ns[2]) * 1e-9
    p = path.sample(t_mid)[0]
    assert np.isclose(p[0], 0.45) and np.isclose(p[1], 0.10) and 0.45 < p[2] < 0.55
    R = path.sample_orientation(t_mid)[0]
    turn = pin.log3(R @ matrix(SQUARE[1][1]).T)
    full = pin.log3(matrix(SQUARE[2][1]) @ matrix(SQUARE[1][1]).T)
    assert np.linalg.norm(np.cross(turn, full)) < 1e-12 and 0 < turn @ full < full @ full


def test_a_single_pose_is_a_point():
    path = PosePath([SQUARE[2]], **LIMITS)
    assert path.duration == 0.0 and path.knot_times_ns == [0]
    assert np.array_equal(path.sample(0.0)[0], SQUARE[2][0])
    assert np.array_equal(path.sample_orientation(3.0)[0], matrix(SQUARE[2][1]))
