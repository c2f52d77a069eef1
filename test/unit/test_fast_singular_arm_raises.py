"""At a kinematic singularity the tick raises numpy.linalg.LinAlgError, never a NaN torque.

The paper's arm stretched out (q = 0) has rank-1 J: J J^T is not positive definite.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.idic_terms import IdicTerms
from ddarm_idic.core.model import load_arm_model


@pytest.mark.parametrize("secondary", [True, False])
def test_stretched_arm_is_a_linalg_error(secondary):
    arm = load_arm_model()
    q, dq = np.zeros(arm.n), np.array([0.1, -0.2, 0.3])
    reference = TaskReference(np.array([0.9, 0.0]), np.zeros(2), np.zeros(2))
    with pytest.raises(np.linalg.LinAlgError):
        IdicController(arm).compute(q, dq, np.zeros(2), reference, secondary_task=secondary)
    with pytest.raises(np.linalg.LinAlgError):
        IdicTerms(arm).compute(q, dq, None, 100.0, secondary_task=secondary)


def test_controller_recovers_after_a_singular_tick():
    arm = load_arm_model()
    controller = IdicController(arm)
    reference = TaskReference(np.array([0.5, 0.3]), np.zeros(2), np.zeros(2))
    with pytest.raises(np.linalg.LinAlgError):
        controller.compute(np.zeros(3), np.zeros(3), np.zeros(2), reference)
    out = controller.compute(np.array([1.2, -1.9, -1.1]), np.zeros(3), np.zeros(2), reference)
    assert np.all(np.isfinite(out.tau))
