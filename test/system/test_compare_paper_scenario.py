"""`compare --out DIR`: the paper scenario under the four laws, and what the comparison claims.

One run of the console script (the ROS-free core, two worker processes) writes
comparison.json, comparison.md and comparison.png.  IDIC's row must carry the demo's
numbers (0.0132 mm before contact, 135.13 N peak) and equal the core scenario run here in
this process; the paper's claim (eqs. 25-27) must show: W = I's null velocity error in
contact is at least 10x IDIC's, in the common measure and in W = I's own coordinates, and
IDIC has the smallest null error in contact and after the impact of the four laws.
"""

import json
import subprocess

import pytest

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.cli.compare import METRICS
from conftest import executable

LAWS = ("idic", "identity_weighting", "projected_osc", "no_null_control")


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    run = subprocess.run([executable("compare"), "--out", str(out), "--jobs", "2"],
                         capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    return out, json.loads((out / "comparison.json").read_text()), run.stdout


def test_every_law_has_every_metric(comparison):
    out, document, stdout = comparison
    rows = document["controllers"]
    assert tuple(rows) == LAWS
    for law, row in rows.items():
        for key in METRICS:
            assert isinstance(row[key], float), (law, key, row[key])
    table = (out / "comparison.md").read_text()
    assert all(f"| `{law}` |" in table for law in LAWS) and table.strip() in stdout
    png = (out / "comparison.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 50_000


def test_idic_row_is_the_demo_scenario(comparison):
    _, document, _ = comparison
    idic = document["controllers"]["idic"]
    assert round(idic["pre_contact_max_error_mm"], 4) == 0.0132
    assert round(idic["contact_peak_force_N"], 2) == 135.13
    core = run_scenario(load_arm_model(), ScenarioConfig())
    assert idic["pre_contact_max_error_mm"] == core.max_free_motion_error() * 1e3
    assert idic["contact_peak_force_N"] == core.peak_contact_force()
    assert idic["manipulability_min"] == float(core.manipulability.min())
    assert idic["first_contact_s"] == pytest.approx(core.first_contact_time(), abs=1e-9)


def test_contact_force_reaches_the_null_motion_only_without_w_equal_h(comparison):
    _, document, _ = comparison
    rows = document["controllers"]
    idic, w_i = rows["idic"], rows["identity_weighting"]
    assert w_i["null_velocity_error_contact_median"] >= 10 * idic["null_velocity_error_contact_median"]
    own = "own_frame_null_velocity_error_contact_median_rad_s"
    assert w_i[own] >= 10 * idic[own]
    for key in ("null_velocity_error_contact_median", "null_velocity_error_impact_max"):
        assert idic[key] == min(row[key] for row in rows.values()), key


@pytest.mark.parametrize("args, message", [
    (["--laws", "idic,osc"], "unknown law"),
    (["--jobs", "0"], "--jobs must be at least 1"),
])
def test_bad_options_exit_2(tmp_path, args, message):
    run = subprocess.run([executable("compare"), "--out", str(tmp_path), *args],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and message in run.stderr
