"""`analyze --compare BAG BAG --out DIR`: the comparison sheet and table from recorded bags.

Two bags of the paper scenario written from the ROS-free core (``core_bag``, as the nodes
would publish it), one with IDIC and one with W = I, analysed at the default 1 kHz: the
comparison.json rows must match the core's own comparison of the same two runs (same
definitions, states at 1 kHz instead of the 250 Hz ticks; the force goes through the
sensor frame and back, hence 1e-9 rather than bit equality), and bad option combinations
exit with 2 and a message.
"""

import json
import subprocess

import pytest

from ddarm_idic.cli.compare import comparison_metrics, core_run
from ddarm_idic.bag.core_bag import core_bags, write_core_bag
from conftest import executable

LABELS = ("idic", "identity_weighting")


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    idic = core_bags(tmp_path_factory.getbasetemp() / "shared")["mcap"]
    w_i = tmp_path_factory.mktemp("bags") / "identity_weighting"
    write_core_bag({w_i: "mcap"}, law="identity_weighting")
    return idic, w_i


def analyze(*args):
    return subprocess.run([executable("analyze"), *map(str, args), "--quiet"],
                          capture_output=True, text=True, timeout=600)


def test_compared_bags_give_the_core_comparison(bags, tmp_path):
    run = analyze("--compare", *bags, "--labels", ",".join(LABELS), "--out", tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    rows = json.loads((tmp_path / "comparison.json").read_text())["controllers"]
    assert tuple(rows) == LABELS
    assert (tmp_path / "comparison.png").read_bytes()[:4] == b"\x89PNG"
    for law in LABELS:
        core = comparison_metrics(core_run(law))
        bag = rows[law]
        assert bag["contact_peak_force_N"] == pytest.approx(core["contact_peak_force_N"], rel=1e-9)
        assert bag["first_contact_s"] == pytest.approx(core["first_contact_s"], abs=1e-9)
        assert bag["contact_mean_force_N"] == pytest.approx(core["contact_mean_force_N"], rel=1e-9)
        assert bag["manipulability_min"] == pytest.approx(core["manipulability_min"], rel=1e-3)
        # 1 kHz states against 250 Hz ticks: the same curves, sampled differently
        for key in ("pre_contact_max_error_mm", "null_velocity_error_contact_median",
                    "null_velocity_error_impact_max", "peak_torque_Nm"):
            assert bag[key] == pytest.approx(core[key], rel=0.05), (law, key)
    assert rows["identity_weighting"]["null_velocity_error_contact_median"] >= \
        10 * rows["idic"]["null_velocity_error_contact_median"]


@pytest.mark.parametrize("extra, message", [
    (["--labels", "a"], "--labels needs 2"),
    (["--labels", "a,a"], "distinct names"),
])
def test_bad_labels_exit_2(bags, tmp_path, extra, message):
    run = analyze("--compare", *bags, *extra, "--out", tmp_path)
    assert run.returncode == 2 and message in run.stderr


def test_bag_and_compare_together_exit_2(bags, tmp_path):
    run = analyze(bags[0], "--compare", *bags, "--out", tmp_path)
    assert run.returncode == 2 and "either one BAG or --compare" in run.stderr
    run = analyze("--out", tmp_path)
    assert run.returncode == 2 and "either one BAG or --compare" in run.stderr
