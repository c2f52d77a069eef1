"""The parameter file's own point is the core's run: ``config/ddarm_idic.yaml`` read by the
sweep gives the paper's values (eq. 30, section 5, a lockstep driver) and its row holds,
to the bit, the comparison's metrics of ``run_scenario(ScenarioConfig())``, the paper's
figures among them (0.0132 mm before contact, 135.13 N peak, 51.63 N at the path's midpoint),
and the verdict stable.  ``config/panda.yaml`` gives the Panda's gains and contact plane.
A file the run cannot take is refused with the reason."""

import numpy as np
import pytest

from conftest import CONFIG, REPO
from ddarm_idic.analysis import comparison
from ddarm_idic.analysis.sweep import SweepError, build, load_base, run_point
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario

DURATION = 3.4  # s: past the contact (2.67-3.26 s) and the path's midpoint (3 s)


def test_paper_point_row_is_the_core_run():
    base = load_base(CONFIG, duration=DURATION)
    assert base.values == {
        "Kd": 900.0, "Bd": 60.0, "alpha": 0.8, "beta_N": 20.0, "kappa": 100.0,
        "controller_law": "idic", "wall_stiffness": 200000.0, "integration_rate": 25000.0,
        "control_rate": 250.0, "command_delay": 0.0, "latency_compensation": False,
        "link_mass_scale": 1.0, "payload_mass": 0.0}
    row = run_point(base, {})
    arm = load_arm_model()
    result = run_scenario(arm, ScenarioConfig(duration=DURATION))
    expected = comparison.comparison_metrics(
        comparison.comparison_run_from_scenario(arm, result, "", 100.0))
    for key in comparison.METRICS:
        assert row[key] == expected[key], key
    assert row["force_at_path_midpoint_N"] == float(np.linalg.norm(result.f[750]))
    assert round(row["pre_contact_max_error_mm"], 4) == 0.0132
    assert round(row["contact_peak_force_N"], 2) == 135.13
    assert round(row["force_at_path_midpoint_N"], 2) == 51.63
    assert row["verdict"] == "stable" and row["non_finite"] is False


def test_panda_file_gives_the_panda_scenario():
    base = load_base(REPO / "config" / "panda.yaml", duration=0.1)
    arm, config = build(base, {"Kd": 1200.0})
    assert arm.n == 7 and arm.m == 6 and config.basis == "weighted"
    np.testing.assert_array_equal(np.diag(config.gains.Kd), [1200.0] * 3 + [30.0, 30.0, 10.0])
    np.testing.assert_array_equal(np.diag(config.gains.Bd), [60.0] * 3 + [6.0, 6.0, 0.3])
    assert config.wall.normal == (0.0, 0.0, -1.0) and config.wall.point == (0.45, 0.0, 0.33)
    assert np.array_equal(config.path.orientation, np.diag([1.0, -1.0, -1.0]))


@pytest.mark.parametrize("text, reason", [
    ("not: [yaml", "is not YAML"),
    ("recorder:\n  ros__parameters: {}\n", "has none of the sections"),
    ("idic_controller:\n  ros__parameters:\n    use_force_feedback: false\n", "use_force_feedback"),
    ("idic_controller:\n  ros__parameters:\n    torque_rate_limit: 100.0\n", "torque_rate_limit"),
    ("idic_controller:\n  ros__parameters:\n    Kd: [1.0, 2.0, 3.0]\n", "Kd: must have 4 values"),
    ("idic_controller:\n  ros__parameters:\n    alpha: 1.5\n", "alpha: 1.5 is outside"),
    ("idic_controller:\n  ros__parameters:\n    arm: ur5\n", "arm: must be one of"),
    ("simulator:\n  ros__parameters:\n    integration_rate: 1000.5\n", "whole number"),
    ("trajectory:\n  ros__parameters:\n    radius: -0.1\n", "trajectory: radius"),
    ("trajectory:\n  ros__parameters:\n    path: poses\n", "the circle only"),
    ("idic_controller:\n  ros__parameters:\n    impedance_frame: end_effector\n",
     "impedance_frame: end_effector is not modelled"),
])
def test_bad_parameter_file_refused(tmp_path, text, reason):
    path = tmp_path / "params.yaml"
    path.write_text(text)
    with pytest.raises(SweepError, match=reason):
        load_base(path)


def test_missing_parameter_file_refused(tmp_path):
    with pytest.raises(SweepError, match="cannot read the parameter file"):
        load_base(tmp_path / "none.yaml")
