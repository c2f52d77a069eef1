"""The paper scenario's figures are those of the package before any-arm support, to the printed digit:
lockstep max free-motion error 0.0132 mm, peak contact force 135.13 N, 51.63 N at the deepest
point (t = 3 s); planar task x, y with the Euclidean null basis and
manipulability, as before."""

import pytest

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.cli.scenario import scenario_metrics


@pytest.fixture(scope="module")
def paper():
    arm = load_arm_model()
    config = ScenarioConfig()
    result = run_scenario(arm, config)
    return scenario_metrics(result, arm, config), result


def test_paper_numbers(paper):
    metrics, result = paper
    assert (metrics["n"], metrics["m"], metrics["r"]) == (3, 2, 1)
    assert metrics["basis"] == "euclidean" and metrics["objective"] == "manipulability"
    assert round(metrics["pre_contact_max_position_error_mm"], 4) == 0.0132
    assert round(metrics["peak_contact_force_N"], 2) == 135.13
    assert metrics["deepest_point_time_s"] == 3.0
    assert round(metrics["deepest_point_force_N"], 2) == 51.63
    assert metrics["pre_contact_max_orientation_error_mrad"] is None
    assert result.e.shape == result.x.shape  # planar: every task row is a position row
