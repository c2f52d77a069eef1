"""A force reference that is not m finite numbers is rejected by the controller with a
ValueError naming the problem, before any state changes: the next valid tick is bit-identical to
that of a controller that never saw the bad one."""

import numpy as np
import pytest

from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.laws import LAWS, TaskReference
from ddarm_idic.core.model import load_arm_model

ARM = load_arm_model()
Q, DQ, F = np.array([0.3, 1.2, 0.9]), np.array([0.2, -0.1, 0.3]), np.array([5.0, 0.0])
BAD = {
    "too short": ([30.0], "must have 2 values"),
    "too long": ([30.0, 0.0, 0.0], "must have 2 values"),
    "a matrix": (np.zeros((2, 2)), "must have 2 values"),
    "NaN": ([np.nan, 0.0], "must be finite"),
    "inf": ([0.0, -np.inf], "must be finite"),
    "not numbers": (["a", "b"], "must be 2 numbers"),
}


def reference(force=None):
    return TaskReference(np.array([0.5, 0.1]), np.zeros(2), np.zeros(2), force=force)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("case", BAD)
def test_bad_force_reference_raises_and_changes_nothing(law, case):
    bad, message = BAD[case]
    seen_bad, clean = IdicController(ARM, law=law), IdicController(ARM, law=law)
    good = reference(np.array([30.0, 0.0]))
    seen_bad.compute(Q, DQ, F, good)
    clean.compute(Q, DQ, F, good)
    with pytest.raises(ValueError, match=message):
        seen_bad.compute(Q + 0.01, DQ, F, reference(bad))
    after_bad = seen_bad.compute(Q + 0.02, DQ, F, good)
    after_clean = clean.compute(Q + 0.02, DQ, F, good)
    assert np.array_equal(after_bad.tau_unclipped, after_clean.tau_unclipped)
    assert np.all(np.isfinite(after_bad.tau))
