"""Pinocchio 4's computeAllTerms fills both triangles of data.M (the tick copies it unmirrored).

The tuned path uses data.M as H without mirroring the upper triangle; this pins the
behaviour it relies on, on arms of three sizes, at random states.
"""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.dynamics import mass_matrix
from ddarm_idic.core.model import load_arm_model
from fast_arms import PLANAR4, SPATIAL6, load_chain, well_conditioned_states


@pytest.fixture(scope="module", params=["paper", "planar4", "spatial6"])
def arm(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp(request.param)
    if request.param == "paper":
        return load_arm_model()
    if request.param == "planar4":
        return load_chain(tmp, PLANAR4, ("x", "y"), "planar4")
    return load_chain(tmp, SPATIAL6, ("x", "y", "z"), "spatial6")


def test_compute_all_terms_leaves_a_symmetric_mass_matrix(arm):
    data = arm.model.createData()
    for q, dq in well_conditioned_states(arm, 5, seed=41, min_sigma=0.0):
        pin.computeAllTerms(arm.model, data, q, dq)
        M = data.M.copy()
        np.testing.assert_array_equal(M, M.T)
        np.testing.assert_allclose(M, mass_matrix(arm, q), rtol=1e-13, atol=1e-14)
        assert np.any(np.tril(M, -1) != 0.0)  # the lower triangle is really filled
