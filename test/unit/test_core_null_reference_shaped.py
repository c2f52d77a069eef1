"""Start from wherever the arm is (docs/equations.md): the shaped null reference.  The soft
speed limit leaves x_Nd' alone up to half the limit and keeps |V x_Nd'| below the limit however
large the reference; its x_Nd'' is the time derivative of the limited x_Nd' (central
differences along a moving reference and a rotating basis).  kappa's ramp: at a fixed state the
controller's x_Nd' at tick k is rho(k dt / T) times the unramped one, rho = 10u^3 - 15u^4 + 6u^5,
and x_Nd'' gains rho' x_Nd'(unramped); the ramp starts again after a tick without the secondary
task and after reset(); the torque it changes causes no task acceleration (J H^-1 dtau = 0)."""

import numpy as np
import pytest

from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.idic_terms import idic_terms_arrays, limited_null_speed
from ddarm_idic.core.kinematics import end_effector_position, jacobian
from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.model import load_arm_model

LIMIT = 2.0


def basis(t):
    """An orthonormal n x 2 basis turning with t (n = 4) and its rate."""
    c, s = np.cos(0.7 * t), np.sin(0.7 * t)
    R = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, np.cos(t), -np.sin(t)],
                  [0, 0, np.sin(t), np.cos(t)]])
    dR = np.array([[-0.7 * s, -0.7 * c, 0, 0], [0.7 * c, -0.7 * s, 0, 0],
                   [0, 0, -np.sin(t), -np.cos(t)], [0, 0, np.cos(t), -np.sin(t)]])
    E = np.eye(4)[:, [0, 2]]
    return R @ E, dR @ E


def raw(t):
    x = np.array([3.0 * t ** 2 - 0.5, 1.2 * np.sin(2.0 * t)])
    return x, np.array([6.0 * t, 2.4 * np.cos(2.0 * t)])


def limited(t):
    V, dV = basis(t)
    x, dx = raw(t)
    return limited_null_speed(V, dV, x, dx, LIMIT)


def test_below_the_knee_unchanged_above_it_bounded():
    V, dV = basis(0.3)
    small = np.array([0.3, -0.5])  # |V x| = 0.58 < 1
    out = limited_null_speed(V, dV, small, np.array([1.0, 2.0]), LIMIT)
    assert np.array_equal(out[0], small) and np.array_equal(out[1], [1.0, 2.0])
    for scale in (1.1, 2.0, 10.0, 1e6):
        x = scale * np.array([0.6, 0.8])
        speed = np.linalg.norm(V @ limited_null_speed(V, dV, x, x, LIMIT)[0])
        assert 1.0 < speed < LIMIT and np.linalg.norm(V @ x) > speed
    psi = [np.linalg.norm(V @ limited_null_speed(V, dV, s * np.array([0.6, 0.8]), dV[:2, 0],
                                                 LIMIT)[0]) for s in np.linspace(0.0, 5.0, 501)]
    assert np.all(np.diff(psi) >= 0.0)  # monotone in the reference's size


@pytest.mark.parametrize("t", [0.2, 0.6, 0.9, 1.4, 2.5])
def test_limited_acceleration_is_the_rate_of_the_limited_velocity(t):
    h = 1e-6
    rate = (limited(t + h)[0] - limited(t - h)[0]) / (2 * h)
    np.testing.assert_allclose(limited(t)[1], rate, rtol=1e-6, atol=1e-7)


def ticks(controller, q, dq, reference, count, secondary=True):
    outs = []
    for _ in range(count):
        controller.previous_V = None  # the same state every tick: the same V
        outs.append(controller.compute(q, dq, np.zeros(2), reference, secondary))
    return outs


def test_kappa_ramp_rho_and_its_rate():
    arm = load_arm_model()
    q, dq = np.array([1.2, -2.0, -1.4]), np.array([0.3, -0.2, 0.5])
    reference = TaskReference(end_effector_position(arm, q), np.zeros(2), np.zeros(2))
    T, dt = 0.1, 0.004
    full = IdicController(arm)
    want = full.compute(q, dq, np.zeros(2), reference)
    ramped = IdicController(arm, null_ramp_time=T, control_period=dt)
    terms = ramped._setup.idic_terms
    outs = ticks(ramped, q, dq, reference, 30)
    H, J = mass_matrix(arm, q), jacobian(arm, q)
    for k, out in enumerate(outs):
        u = min(k * dt / T, 1.0)
        rho = u ** 3 * (10 - 15 * u + 6 * u * u)
        np.testing.assert_allclose(out.dx_Nd, rho * want.dx_Nd, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(J @ np.linalg.solve(H, out.tau - want.tau), 0.0, atol=1e-9)
    assert terms.null_scale == 1.0 and terms.null_scale_rate == 0.0
    assert np.array_equal(outs[-1].tau, want.tau)  # after the ramp: the tick without it
    # the rate term: x_Nd'' - rho x_Nd''(full) = rho' x_Nd'(full)
    ramped.reset()
    ramped.compute(q, dq, np.zeros(2), reference)
    ramped.compute(q, dq, np.zeros(2), reference)
    args = terms.pinocchio_terms(q, dq, None)
    from_kernel = _terms_null(terms, args, q)  # the ramp as the last tick (k = 1) left it
    unramped = _terms_null(terms, args, q, scale=(1.0, 0.0))
    u = dt / T
    rho, drho = u ** 3 * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) ** 2 / T
    np.testing.assert_allclose(from_kernel[1], rho * unramped[1] + drho * unramped[0], rtol=1e-10)
    # starts again after a hold tick and after reset
    ticks(ramped, q, dq, reference, 1, secondary=False)
    assert np.array_equal(ticks(ramped, q, dq, reference, 1)[0].dx_Nd, [0.0])
    ramped.reset()
    assert np.array_equal(ticks(ramped, q, dq, reference, 1)[0].dx_Nd, [0.0])


def _terms_null(terms, args, q, scale=None):
    """(x_Nd', x_Nd'') of the compiled terms (kappa 100) with the terms' ramp or ``scale`` =
    (rho, rho')."""
    saved = terms.null_scale, terms.null_scale_rate
    if scale is not None:
        terms.null_scale, terms.null_scale_rate = scale
    out = idic_terms_arrays(*args, 100.0, *terms.options(q))
    terms.null_scale, terms.null_scale_rate = saved
    return out[13], out[14]
