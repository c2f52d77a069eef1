"""The control laws against eq. (23) derived here from scratch, without the decomposition code.

At random states, references and contact forces of the paper's arm, every term is built
independently of ``ddarm_idic.core``'s decomposition and dynamics:

* H(q): the closed-form mass matrix of the planar arm (``core_cases.closed_form_mass_matrix``);
* n(q, q'): Christoffel symbols of that H (central differences in q); gravity is along -z,
  normal to the plane of motion, so it adds nothing;
* x = k(q), J(q): the planar forward kinematics in closed form; h = J' q' by a central
  difference of J along q';
* V: the unit null vector of J as the cross product of its two rows (J V = 0, the sign of the
  generalized cross product), J_N = (V^T W V)^-1 V^T W (eq. 10), J_N' q' by a central
  difference along q';
* J_E = [J; J_N] (eq. 12) inverted with ``numpy.linalg.inv`` (not [J_W^+ V]),
  Lambda_E = J_E^-T H J_E^-1 (eq. 17), h_E = [h; h_N] (eq. 19).

Then f_Ec of eq. (23) (M_Ed = Lambda_E, B_Ed = diag(B_d, beta_N Lambda_N), K_Ed = [K_d; 0],
f_E = [f; 0]) and tau = J_E^T f_Ec = J^T f_c + J_N^T f_N (eq. 14).  Checked:

* with W = H: ``idic_torque`` (eqs. 28-29) and ``extended_impedance_torque`` give this tau,
  and tau_P = J^T f_c - J^T J_H^+T n, tau_N = J_N^T f_N - J_N^T V^T n split it as eq. (24);
* with W = I: ``extended_impedance_torque`` on the W = I decomposition gives the W = I tau
  of eq. (23), which differs from IDIC's (the W = H equality is not an accident of the inputs);
* eq. (15): ``null_space_force`` recovers f_N of eq. (23) from that tau, V^T tau = f_N.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import (
    ImpedanceGains,
    extended_impedance_torque,
    idic_torque,
)
from ddarm_idic.core.decomposition import decompose, null_space_force
from ddarm_idic.core.terms import robot_terms
from core_cases import ARM, L, christoffel_coriolis_torque, closed_form_mass_matrix, random_cases
from core_cases import closed_form_tip_jacobian as tip_jacobian

GAINS = ImpedanceGains()
EPS = 1e-6  # central-difference step (rad along q')


def tip_position(q):
    angles = np.cumsum(q)
    return np.array([sum(L[k] * np.cos(angles[k]) for k in range(3)),
                     sum(L[k] * np.sin(angles[k]) for k in range(3))])


def unit_null_vector(q):
    J = tip_jacobian(q)
    v = np.cross(J[0], J[1])
    return (v / np.linalg.norm(v))[:, None]


def null_jacobian(q, metric):
    V = unit_null_vector(q)
    W = metric(q)
    return np.linalg.solve(V.T @ W @ V, V.T @ W)


def along(function, q, dq):
    """d/dt function(q) along q' by a central difference."""
    return (function(q + EPS * dq) - function(q - EPS * dq)) / (2 * EPS)


def general_law_from_scratch(q, dq, reference, dx_Nd, ddx_Nd, f, metric):
    """(tau, f_c, f_N, V, n) of eqs. (23) and (14) for the metric W = metric(q)."""
    H = closed_form_mass_matrix(q)
    n = christoffel_coriolis_torque(q, dq, EPS)
    x, J = tip_position(q), tip_jacobian(q)
    h = along(tip_jacobian, q, dq) @ dq
    V = unit_null_vector(q)
    J_N = null_jacobian(q, metric)
    h_N = along(lambda p: null_jacobian(p, metric), q, dq) @ dq
    J_E = np.vstack((J, J_N))
    J_E_inv = np.linalg.inv(J_E)
    Lambda_E = J_E_inv.T @ H @ J_E_inv
    Lambda_N = V.T @ H @ V
    m, r = 2, 1
    B_Ed = np.zeros((m + r, m + r))
    B_Ed[:m, :m] = GAINS.Bd
    B_Ed[m:, m:] = GAINS.beta_N * Lambda_N
    K_Ed = np.vstack((GAINS.Kd, np.zeros((r, m))))
    de_E = np.concatenate((reference.dx - J @ dq, dx_Nd - J_N @ dq))
    ddx_Ed = np.concatenate((reference.ddx, ddx_Nd))
    h_E = np.concatenate((h, h_N))
    f_E = np.concatenate((f, np.zeros(r)))
    f_Ec = (Lambda_E @ (ddx_Ed - h_E) + B_Ed @ de_E + K_Ed @ (reference.x - x)
            + (1.0 - GAINS.alpha) * f_E + J_E_inv.T @ n)  # (23)
    tau = J_E.T @ f_Ec  # (14)
    return tau, f_Ec[:m], f_Ec[m:], V, n


CASES = random_cases(10, seed=61)


@pytest.mark.parametrize("q, dq, reference, dx_Nd, ddx_Nd, f", CASES)
def test_idic_and_the_general_law_with_w_equal_h_are_eq_23(q, dq, reference, dx_Nd, ddx_Nd, f):
    tau, f_c, f_N, V, n = general_law_from_scratch(
        q, dq, reference, dx_Nd, ddx_Nd, f, closed_form_mass_matrix)
    scale = np.abs(tau).max()
    terms = robot_terms(ARM, q, dq)
    ets = decompose(terms, terms.H, terms.dH)
    idic = idic_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS)
    general = extended_impedance_torque(ets, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS)
    for torques in (idic, general):
        np.testing.assert_allclose(torques.tau, tau, rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(torques.n, n, rtol=0, atol=1e-6 * np.abs(n).max())
        # eq. (24): tau_P = J^T (f_c - J_H^+T n), tau_N = J_N^T (f_N - V^T n), J_N = V^T H / Lambda_N
        J, H = tip_jacobian(q), closed_form_mass_matrix(q)
        J_H = np.linalg.solve(H, J.T) @ np.linalg.inv(J @ np.linalg.solve(H, J.T))
        J_N = (V.T @ H) / (V.T @ H @ V)
        np.testing.assert_allclose(torques.tau_P, J.T @ (f_c - J_H.T @ n), rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(torques.tau_N, J_N.T @ (f_N - V.T @ n), rtol=0, atol=1e-6 * scale)


@pytest.mark.parametrize("q, dq, reference, dx_Nd, ddx_Nd, f", CASES)
def test_general_law_with_w_equal_i_is_eq_23_and_not_idic(q, dq, reference, dx_Nd, ddx_Nd, f):
    identity = lambda q: np.eye(3)  # noqa: E731
    tau_I, *_ = general_law_from_scratch(q, dq, reference, dx_Nd, ddx_Nd, f, identity)
    tau_H, *_ = general_law_from_scratch(q, dq, reference, dx_Nd, ddx_Nd, f, closed_form_mass_matrix)
    scale = np.abs(tau_I).max()
    terms = robot_terms(ARM, q, dq)
    ets_I = decompose(terms, np.eye(ARM.n), np.zeros((ARM.n, ARM.n)))
    general = extended_impedance_torque(ets_I, terms.x, reference, dx_Nd, ddx_Nd, f, GAINS)
    np.testing.assert_allclose(general.tau, tau_I, rtol=0, atol=1e-6 * scale)
    assert np.abs(tau_I - tau_H).max() > 1e-3 * scale  # the metric matters for these inputs


@pytest.mark.parametrize("q, dq, reference, dx_Nd, ddx_Nd, f", CASES)
def test_null_space_force_recovers_f_n_of_eq_23(q, dq, reference, dx_Nd, ddx_Nd, f):
    for metric in (closed_form_mass_matrix, lambda q: np.eye(3)):
        tau, _, f_N, V, _ = general_law_from_scratch(q, dq, reference, dx_Nd, ddx_Nd, f, metric)
        assert np.abs(f_N).max() > 1e-3  # a force that is there to recover
        np.testing.assert_allclose(null_space_force(V, tau), f_N, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
