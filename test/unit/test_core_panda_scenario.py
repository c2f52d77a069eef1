"""The Panda analogue of the paper's scenario (ROS-free core): acceptance figures of the issue.

Pose task (m = 6, r = 1) and position task (m = 3, r = 4), 250 Hz control, 25 kHz integration,
the circle of radius 0.15 m in the plane x = 0.45 m, the table 0.12 m below its centre:

* before the first contact: position error <= 0.5 mm (both tasks), orientation error
  <= 1 mrad (pose);
* in contact the force follows the K_d prediction of the closed loop (eq. 20 with M = Lambda,
  the end effector held on the table; see ddarm_idic.cli.scenario): within 10 % on the mean
  after the impact and 5 % at the deepest point;
* the null motion is not disturbed by the impact (eq. 27: f has no effect on the null
  dynamics): in contact the null velocity error stays below 1 % of the null velocity's peak
  (and below 10 % in the 0.1 s after impact), and a run without the table has a null error
  of the same size over the same ticks;
* ``scenario --arm panda --task position --out DIR`` writes metrics_core.json with the
  issue's keys and the figure.
"""

import dataclasses
import json

import numpy as np
import pytest

from ddarm_idic.core.scenario import panda_scenario, run_scenario
from ddarm_idic.cli import scenario as tool
from panda_cases import panda


@pytest.fixture(scope="module")
def pose_runs():
    arm = panda("pose")
    config = panda_scenario(arm)
    with_table = run_scenario(arm, config)
    without = run_scenario(arm, dataclasses.replace(config, wall=None))
    return arm, config, with_table, without


@pytest.fixture(scope="module")
def position_tool_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("panda_position")
    assert tool.main(["--arm", "panda", "--task", "position", "--out", str(out)]) == 0
    return json.loads((out / "metrics_core.json").read_text()), out


def test_pose_task_tracks_before_contact(pose_runs):
    arm, config, result, _ = pose_runs
    assert (arm.n, arm.m, arm.r) == (7, 6, 1)
    assert 2.5 < result.first_contact_time() < 2.8  # the path reaches the table at ~2.67 s
    assert result.max_free_motion_error() <= 0.5e-3
    assert result.max_free_motion_orientation_error() <= 1e-3
    assert result.peak_contact_force() > 50.0  # it did press on the table


def test_pose_task_contact_force_follows_the_kd_prediction(pose_runs):
    arm, config, result, _ = pose_runs
    metrics = tool.scenario_metrics(result, arm, config)
    assert metrics["contact_settled_mean_force_N"] == pytest.approx(
        metrics["contact_settled_mean_force_predicted_N"], rel=0.10)
    assert metrics["deepest_point_force_N"] == pytest.approx(metrics["deepest_point_force_predicted_N"], rel=0.05)
    # the static part alone, K_d 0.03 m / (alpha + K_d / K_e), is 33.6 N
    assert metrics["deepest_point_force_static_N"] == pytest.approx(900 * 0.03 / (0.8 + 900 / 2e5), rel=1e-6)


def test_pose_task_null_motion_ignores_the_impact(pose_runs):
    arm, config, result, without = pose_runs
    contact = result.contact_mask()
    peak = np.abs(result.dx_Nd).max()
    error = np.linalg.norm(result.dx_N - result.dx_Nd, axis=1)
    error_without = np.linalg.norm(without.dx_N - without.dx_Nd, axis=1)
    first = result.first_contact_time()
    impact = (result.t >= first) & (result.t < first + 0.1)
    assert peak > 0.01  # the null motion is not trivial
    assert np.median(error[contact]) < 0.01 * peak
    assert error[impact].max() < 0.10 * peak
    assert np.median(error_without[contact]) < 0.01 * peak


def test_position_task_through_the_scenario_tool(position_tool_run):
    metrics, out = position_tool_run
    assert (metrics["n"], metrics["m"], metrics["r"]) == (7, 3, 4)
    for key in ("pre_contact_max_position_error_mm", "pre_contact_max_orientation_error_mrad",
                "contact_mean_force_N", "null_velocity_error_contact_median"):
        assert key in metrics
    assert metrics["pre_contact_max_orientation_error_mrad"] is None  # no orientation rows
    assert metrics["pre_contact_max_position_error_mm"] <= 0.5
    assert metrics["contact_settled_mean_force_N"] == pytest.approx(
        metrics["contact_settled_mean_force_predicted_N"], rel=0.10)
    assert metrics["deepest_point_force_N"] == pytest.approx(metrics["deepest_point_force_predicted_N"], rel=0.05)
    peak = metrics["null_velocity_reference_peak"]
    assert peak > 0.01
    assert metrics["null_velocity_error_contact_median"] < 0.01 * peak
    assert metrics["null_velocity_error_impact_max"] < 0.10 * peak
    assert (out / "fig3_core.png").stat().st_size > 10_000
