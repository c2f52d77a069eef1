"""dJ/dq_i, J' and grad m from the frame Jacobian alone (serial-chain formulas) are right.

Checked, on the paper's arm, a 4-joint planar arm and a 6-joint spatial arm with a
prismatic joint, against Pinocchio's Jacobian time variation and against central
finite differences of J and of m, for both implementations (compiled loops, numpy).
"""

import numpy as np
import pinocchio as pin
import pytest

from ddarm_idic.core.chain_derivatives import supports_chain_formula
from ddarm_idic.core.kinematics import LWA, jacobian, jacobian_time_derivative
from ddarm_idic.core.objectives.manipulability import manipulability
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.small_linalg import IMPLEMENTATIONS
from fast_arms import PLANAR4, SPATIAL6, load_chain, well_conditioned_states

BACKENDS = ("loops", "numpy")


@pytest.fixture(scope="module", params=["paper", "planar4", "spatial6_xyz", "spatial6_zx"])
def arm(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp(request.param)
    if request.param == "paper":
        return load_arm_model()
    if request.param == "planar4":
        return load_chain(tmp, PLANAR4, ("x", "y"), "planar4")
    axes = ("x", "y", "z") if request.param == "spatial6_xyz" else ("z", "x")
    return load_chain(tmp, SPATIAL6, axes, "spatial6")


def frame_jacobian6(arm, q):
    return pin.computeFrameJacobian(arm.model, arm.model.createData(), q, arm.ee_frame_id, LWA)


def test_models_qualify_for_the_chain_formulas(arm):
    assert supports_chain_formula(arm.model)


def test_a_multi_dof_joint_does_not_qualify():
    model = pin.Model()
    model.addJoint(0, pin.JointModelSphericalZYX(), pin.SE3.Identity(), "wrist")
    assert model.nq == model.nv == 3
    assert not supports_chain_formula(model)


@pytest.mark.parametrize("backend", BACKENDS)
def test_partials_match_pinocchio_and_finite_differences(arm, backend):
    partials = IMPLEMENTATIONS["task_jacobian_partials"][backend]
    eps = 1e-6
    for q, _ in well_conditioned_states(arm, 3, seed=11):
        got = partials(frame_jacobian6(arm, q), arm.task_axes)
        assert got.shape == (arm.n, arm.m, arm.n)
        for i in range(arm.n):
            unit = np.zeros(arm.n)
            unit[i] = 1.0
            # J' along the unit velocity e_i is dJ/dq_i
            np.testing.assert_allclose(got[i], jacobian_time_derivative(arm, q, unit), atol=1e-12)
            fd = (jacobian(arm, q + eps * unit) - jacobian(arm, q - eps * unit)) / (2 * eps)
            np.testing.assert_allclose(got[i], fd, atol=1e-8)


@pytest.mark.parametrize("backend", BACKENDS)
def test_rate_matches_pinocchio_time_variation(arm, backend):
    rate = IMPLEMENTATIONS["task_jacobian_rate"][backend]
    for q, dq in well_conditioned_states(arm, 4, seed=12):
        np.testing.assert_allclose(
            rate(frame_jacobian6(arm, q), dq, arm.task_axes),
            jacobian_time_derivative(arm, q, dq),
            atol=1e-12,
        )


@pytest.mark.parametrize("backend", BACKENDS)
def test_manipulability_gradient_matches_finite_differences(arm, backend):
    gradient = IMPLEMENTATIONS["manipulability_gradient"][backend]
    eps = 1e-6
    for q, _ in well_conditioned_states(arm, 3, seed=13):
        J = jacobian(arm, q)
        got = gradient(frame_jacobian6(arm, q), arm.task_axes, np.linalg.pinv(J), manipulability(J))
        fd = np.array([
            (manipulability(jacobian(arm, q + eps * e)) - manipulability(jacobian(arm, q - eps * e)))
            / (2 * eps)
            for e in np.eye(arm.n)
        ])
        np.testing.assert_allclose(got, fd, rtol=1e-6, atol=1e-8 * np.abs(fd).max())
