"""h = J' q' (eq. 2) and h_N = J_N' q' (eq. 19) against central finite differences along a motion.

The motion is q(t) = q0 + q0' t + q0'' t^2 / 2.  J' and J_N' at t = 0 are
estimated by central differences of J(q(t)) and J_N(q(t)) over t = +-eps; J_N is
rebuilt at each q(t) from its definition (eq. 10) with V transported from V(q0)
(the gauge the controller uses) and, for W = H, W = H(q(t)).  Truncation error
is O(eps^2) ~ 1e-10 relative, well inside the 1e-6 tolerance.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import decompose, null_space_basis, null_space_jacobian
from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.kinematics import jacobian, task_drift
from ddarm_idic.core.terms import robot_terms
from core_cases import ARM, random_states

EPS = 1e-5


STATES = random_states(8, seed=21)


def along(q0, dq0, ddq0, t):
    return q0 + dq0 * t + 0.5 * ddq0 * t * t, dq0 + ddq0 * t


def assert_close_relative(actual, expected, rtol):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * max(np.abs(expected).max(), 1e-3))


@pytest.mark.parametrize("q0, dq0, ddq0", STATES)
def test_task_drift_matches_finite_difference_of_jacobian(q0, dq0, ddq0):
    (qp, _), (qm, _) = along(q0, dq0, ddq0, EPS), along(q0, dq0, ddq0, -EPS)
    dJ_fd = (jacobian(ARM, qp) - jacobian(ARM, qm)) / (2 * EPS)
    h_fd = dJ_fd @ dq0
    assert_close_relative(task_drift(ARM, q0, dq0), h_fd, 1e-6)
    terms = robot_terms(ARM, q0, dq0)
    assert_close_relative(terms.dJ, dJ_fd, 1e-6)
    assert_close_relative(terms.h, h_fd, 1e-6)


@pytest.mark.parametrize("metric", ["inertia", "identity", "constant_spd"])
@pytest.mark.parametrize("q0, dq0, ddq0", STATES)
def test_null_drift_matches_finite_difference_of_null_jacobian(q0, dq0, ddq0, metric):
    rng = np.random.default_rng(5)
    A = rng.normal(size=(ARM.n, ARM.n))
    constant = A @ A.T + 0.1 * np.eye(ARM.n)

    def metric_at(q):
        if metric == "inertia":
            return mass_matrix(ARM, q)
        return np.eye(ARM.n) if metric == "identity" else constant

    terms = robot_terms(ARM, q0, dq0)
    W0 = metric_at(q0)
    dW0 = terms.dH if metric == "inertia" else np.zeros((ARM.n, ARM.n))
    ets = decompose(terms, W0, dW0)

    def J_N_at(t):
        q, _ = along(q0, dq0, ddq0, t)
        V = null_space_basis(jacobian(ARM, q), ets.V)
        return null_space_jacobian(V, metric_at(q))

    dJ_N_fd = (J_N_at(EPS) - J_N_at(-EPS)) / (2 * EPS)
    assert_close_relative(ets.h_N, dJ_N_fd @ dq0, 1e-6)
    # and x_N' is J_N q' with J_N of eq. (10)
    np.testing.assert_allclose(ets.dx_N, J_N_at(0.0) @ dq0, rtol=1e-12, atol=1e-14)
