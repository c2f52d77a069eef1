"""The circle in any plane with a fixed or slerped orientation (trajectory for 3-D tasks).

* every point is on the circle (distance R from the centre, in the plane), starting at
  c + R u and turning counter-clockwise about the normal; rest to rest;
* p_d', p_d'' and omega_d, omega_d' are the central differences of p_d and of R_d
  (omega from R' R^T); the slerp ends at the end orientation and keeps a fixed axis;
* in the plane z = 0 it is the paper's CirclePath.
"""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.trajectory import CirclePath, SpatialCircle

R0 = pin.exp3(np.array([0.2, -0.4, 0.1]))
R1 = pin.exp3(np.array([-0.5, 0.3, 0.9]))
PATH = SpatialCircle(center=(0.3, -0.1, 0.5), normal=(0.3, 1.0, 0.5), radius=0.2, duration=4.0,
                     start_angle=0.7, direction=-1.0, zero_direction=(0.0, 0.0, 1.0),
                     orientation=R0, end_orientation=R1)
TIMES = np.linspace(0.05, 3.95, 17)


def test_points_lie_on_the_circle():
    n = np.array(PATH.normal) / np.linalg.norm(PATH.normal)
    for t in TIMES:
        p = PATH.sample(t)[0] - np.array(PATH.center)
        assert np.linalg.norm(p) == pytest.approx(0.2, abs=1e-12)
        assert abs(p @ n) < 1e-12
    for t in (-1.0, 0.0):
        p, v, a = PATH.sample(t)
        np.testing.assert_allclose(p, PATH.start)
        assert not v.any() and not a.any()
    np.testing.assert_allclose(PATH.sample(5.0)[0], PATH.start, atol=1e-12)  # one full turn


def test_rates_are_finite_differences():
    s = 1e-6
    for t in TIMES:
        p, v, a = PATH.sample(t)
        np.testing.assert_allclose(v, (PATH.sample(t + s)[0] - PATH.sample(t - s)[0]) / (2 * s), atol=1e-8)
        np.testing.assert_allclose(a, (PATH.sample(t + s)[1] - PATH.sample(t - s)[1]) / (2 * s), atol=1e-7)
        R, w, dw = PATH.sample_orientation(t)
        dR = (PATH.sample_orientation(t + s)[0] - PATH.sample_orientation(t - s)[0]) / (2 * s)
        W = dR @ R.T  # [omega]x in the base frame
        np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], w, atol=1e-8)
        np.testing.assert_allclose(dw, (PATH.sample_orientation(t + s)[1] - PATH.sample_orientation(t - s)[1]) / (2 * s), atol=1e-7)
        p2, R2, twist, twist_rate = PATH.sample_pose(t)
        np.testing.assert_allclose(twist, np.concatenate((v, w)))
        np.testing.assert_allclose(twist_rate, np.concatenate((a, dw)))


def test_slerp_from_start_to_end_about_a_fixed_axis():
    np.testing.assert_allclose(PATH.sample_orientation(0.0)[0], R0, atol=1e-12)
    np.testing.assert_allclose(PATH.sample_orientation(4.0)[0], R1, atol=1e-12)
    axis = pin.log3(R1 @ R0.T)
    for t in TIMES:
        w = PATH.sample_orientation(t)[1]
        assert np.linalg.norm(np.cross(w, axis)) < 1e-12
    fixed = SpatialCircle(orientation=R0)
    for t in TIMES:
        R, w, dw = fixed.sample_orientation(t)
        np.testing.assert_allclose(R, R0, atol=1e-15)
        assert not w.any() and not dw.any()


def test_counter_clockwise_about_the_normal():
    circle = SpatialCircle(center=(0, 0, 0), normal=(0, 0, 1), radius=1.0, zero_direction=(1, 0, 0))
    p, v, _ = circle.sample(0.5)
    assert np.cross(p, v)[2] > 0.0


def test_in_the_xy_plane_it_is_the_paper_circle():
    paper = CirclePath()
    spatial = SpatialCircle(center=(0.45, 0.0, 0.0), normal=(0.0, 0.0, 1.0), radius=0.25, duration=6.0,
                            start_angle=np.pi, direction=1.0, zero_direction=(1.0, 0.0, 0.0))
    for t in np.linspace(0.0, 6.0, 25):
        for planar, full in zip(paper.sample(t), spatial.sample(t)):
            np.testing.assert_allclose(full[:2], planar, atol=1e-12)
            assert abs(full[2]) < 1e-12


@pytest.mark.parametrize("kwargs", [
    {"radius": 0.0}, {"duration": -1.0}, {"normal": (0, 0, 0)}, {"center": (0, 0)},
    {"zero_direction": (1.0, 0.0, 0.0)}, {"orientation": np.ones((3, 3))}, {"direction": 2},
])
def test_bad_circles_are_rejected(kwargs):
    with pytest.raises(ValueError):
        SpatialCircle(**kwargs)
