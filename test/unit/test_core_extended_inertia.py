"""Lambda_E (eq. 17) and the inertial decoupling with W = H (eq. 25).

* The block formula of eq. (17), written out in the test, equals
  J_E^-T H J_E^-1 with J_E^-1 = inv([J; J_N]) (numpy), for any SPD W.
* With W = H the off-diagonal blocks J_W^+T H V vanish, the task block is
  Lambda = (J H^-1 J^T)^-1 and the null block Lambda_N = V^T H V (eq. 25).
* With W = I they do not vanish (the decoupling is a property of W = H, not of
  the formula), so the check above is not vacuous.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import (
    decompose,
    extended_inertia,
    extended_jacobian_inverse,
    null_inertia,
    null_space_basis,
    null_space_jacobian,
    task_inertia,
    weighted_pseudoinverse,
)
from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.terms import robot_terms
from core_cases import ARM, random_configurations, random_spd

RNG = np.random.default_rng(17)


def eq17_blocks(J, W, H):
    """Lambda_E written block by block as in eq. (17)."""
    J_W = weighted_pseudoinverse(J, W)
    V = null_space_basis(J)
    return np.block([[J_W.T @ H @ J_W, J_W.T @ H @ V], [V.T @ H @ J_W, V.T @ H @ V]]), V


CONFIGS = random_configurations(8, seed=19)


@pytest.mark.parametrize("q", CONFIGS)
def test_eq17_blocks_equal_congruence_of_H(q):
    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    for W in (random_spd(ARM.n, RNG), np.eye(ARM.n), H):
        blocks, V = eq17_blocks(J, W, H)
        J_E_inv = np.linalg.inv(np.vstack((J, null_space_jacobian(V, W))))
        reference = J_E_inv.T @ H @ J_E_inv
        np.testing.assert_allclose(blocks, reference, rtol=1e-9, atol=1e-9 * np.abs(reference).max())
        core = extended_inertia(extended_jacobian_inverse(weighted_pseudoinverse(J, W), V), H)
        np.testing.assert_allclose(core, reference, rtol=1e-9, atol=1e-9 * np.abs(reference).max())


@pytest.mark.parametrize("q", CONFIGS)
def test_inertia_metric_decouples_and_identity_metric_does_not(q):
    m = ARM.m
    J, H = jacobian(ARM, q), mass_matrix(ARM, q)
    Lambda_ref = np.linalg.inv(J @ np.linalg.inv(H) @ J.T)  # eq. (25)

    blocks, V = eq17_blocks(J, H, H)
    scale = np.abs(blocks).max()
    assert np.abs(blocks[:m, m:]).max() < 1e-10 * scale
    assert np.abs(blocks[m:, :m]).max() < 1e-10 * scale
    np.testing.assert_allclose(blocks[:m, :m], Lambda_ref, rtol=1e-9)
    np.testing.assert_allclose(blocks[m:, m:], V.T @ H @ V, rtol=1e-12)
    np.testing.assert_allclose(task_inertia(J, H), Lambda_ref, rtol=1e-9)
    np.testing.assert_allclose(null_inertia(V, H), V.T @ H @ V, rtol=1e-12)

    # the decomposition the controller uses reports the same Lambda for W = H
    terms = robot_terms(ARM, q, np.zeros(ARM.n))
    ets = decompose(terms, terms.H, terms.dH)
    np.testing.assert_allclose(ets.Lambda, Lambda_ref, rtol=1e-9)

    # W = I: coupling blocks are a sizeable fraction of the diagonal blocks
    blocks_I, _ = eq17_blocks(J, np.eye(ARM.n), H)
    coupling = np.abs(blocks_I[:m, m:]).max()
    assert coupling > 1e-3 * np.abs(blocks_I).max()
