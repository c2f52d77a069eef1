"""A run that fails numerically (the controller meets an exactly singular state and raises
LinAlgError; an arithmetic error) is a row with the verdict ``unstable`` and the reason,
not a failed sweep; an error of the input is not hidden that way (SweepError propagates)."""

import numpy as np
import pytest

from conftest import CONFIG
from ddarm_idic.analysis import sweep
from ddarm_idic.analysis.sweep import SweepError, load_base, run_point


@pytest.mark.parametrize("error", [np.linalg.LinAlgError("Singular matrix"),
                                   FloatingPointError("overflow")])
def test_numerical_failure_row(monkeypatch, error):
    base = load_base(CONFIG, duration=0.1)

    def failing(*args, **kwargs):
        raise error

    monkeypatch.setattr(sweep, "run_scenario", failing)
    row = run_point(base, {"Kd": 2000.0})
    assert row["verdict"] == "unstable" and row["non_finite"] is True
    assert row["verdict_reasons"].startswith(f"run failed: {type(error).__name__}")
    assert row["Kd"] == 2000.0 and row["pre_contact_max_error_mm"] is None


def test_bad_point_is_not_a_row():
    base = load_base(CONFIG, duration=0.1)
    with pytest.raises(SweepError, match="outside"):
        run_point(base, {"alpha": 2.0})
