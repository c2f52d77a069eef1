"""`compare --nodes --out DIR`: the scenario through the ROS 2 nodes, one bag per law, the same JSON.

Short (1 s of the path, before the wall, two laws) so that it fits in make test: the console script
runs bringup once per law with controller_law set (on the test's own ROS domain), records a bag each
and analyses them as ``analyze --compare`` does.  Checked: every row has every metric key of the core
comparison plus bringup's figures, each run really ran its law (the controller's log line in
bringup.log), the recorder lost nothing the analysis reads, IDIC tracks the circle's start to < 0.1 mm, and the
bag's figure is the controller's own (the 250 Hz task error bringup collected).
"""

import json
import subprocess

import pytest
import yaml

from ddarm_idic.cli.compare import METRICS
from conftest import executable

LAWS = ("idic", "projected_osc")


def test_compare_through_the_nodes(ros_env, tmp_path):
    out = tmp_path / "compare"
    run = subprocess.run(
        [executable("compare"), "--nodes", "--out", str(out), "--duration", "1.0", "--laws", ",".join(LAWS)],
        env=ros_env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, (run.stdout + run.stderr)[-4000:]
    assert f"ROS_DOMAIN_ID {ros_env['ROS_DOMAIN_ID']}" in run.stdout
    document = json.loads((out / "comparison.json").read_text())
    rows = document["controllers"]
    assert tuple(rows) == LAWS
    for law, row in rows.items():
        assert set(METRICS) <= set(row), law
        assert {"nodes_max_free_motion_error_mm", "nodes_peak_contact_force_N"} <= set(row), law
        assert row["recorder_lost_messages"] == 0, law  # of the topics analysed (not /clock)
        assert row["contact_mean_force_N"] is None  # 1 s of path: the wall is not reached yet
        params = yaml.safe_load((out / "nodes" / law / "params.yaml").read_text())
        assert params["idic_controller"]["ros__parameters"]["controller_law"] == law
        assert params["idic_controller"]["ros__parameters"]["task_axes"] == ["x", "y"]
        assert f"law {law} (" in (out / "nodes" / law / "bringup.log").read_text()
        assert document["definitions"]["sources"][law] == str(out / "bags" / law)
    idic = rows["idic"]
    assert 0.0 < idic["pre_contact_max_error_mm"] < 0.1
    assert idic["pre_contact_max_error_mm"] == pytest.approx(idic["nodes_max_free_motion_error_mm"], rel=0.05)
    assert (out / "comparison.png").read_bytes()[:4] == b"\x89PNG"
    assert "| `projected_osc` |" in (out / "comparison.md").read_text()


def test_missing_parameter_file_exits_2(tmp_path):
    # checked before any node starts
    run = subprocess.run([executable("compare"), "--nodes", "--out", str(tmp_path / "c"),
                          "--params-file", str(tmp_path / "none.yaml")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "does not exist" in run.stderr
