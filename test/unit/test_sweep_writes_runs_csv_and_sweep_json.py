"""What ``sweep --out DIR`` writes: runs.csv with one row per point (the header
:data:`~ddarm_idic.analysis.sweep.COLUMNS`, every parameter's value, floats that read back
to the same double, a verdict), sweep.json (the grid, the base and its digest, the
versions, the stability thresholds, totals that count the rows) and map_Kd_alpha.png, drawn
again by ``--plot-only`` with another metric and a fixed parameter."""

import csv
import json

from conftest import CONFIG
from ddarm_idic.analysis.stability import VERDICTS
from ddarm_idic.analysis.sweep import COLUMNS, PARAMETERS
from ddarm_idic.cli import sweep as cli

PNG = b"\x89PNG\r\n\x1a\n"


def test_outputs(tmp_path):
    out = tmp_path / "out"
    argv = ["--serial", "--no-progress", "--params-file", str(CONFIG), "--duration", "0.25",
            "--grid", "Kd=400:1600:3", "--grid", "alpha=0.8,1", "--grid", "command_delay=0,0.004",
            "--set", "beta_N=25", "--out", str(out)]
    assert cli.main(argv) == 0
    with open(out / "runs.csv", newline="") as handle:
        table = list(csv.reader(handle))
    assert tuple(table[0]) == COLUMNS
    rows = [dict(zip(table[0], line)) for line in table[1:]]
    assert len(rows) == 12 and [int(r["run"]) for r in rows] == list(range(12))
    assert {(float(r["Kd"]), float(r["alpha"]), float(r["command_delay"])) for r in rows} == {
        (k, a, d) for k in (400.0, 1000.0, 1600.0) for a in (0.8, 1.0) for d in (0.0, 0.004)}
    for r in rows:
        assert r["beta_N"] == "25.0" and r["controller_law"] == "idic"
        assert r["verdict"] in VERDICTS
        assert float(r["pre_contact_max_error_mm"]) > 0.0
        assert repr(float(r["pre_contact_max_error_mm"])) == r["pre_contact_max_error_mm"]
        assert json.loads(r["key"]) == {"Kd": float(r["Kd"]), "alpha": float(r["alpha"]),
                                        "command_delay": float(r["command_delay"])}
    document = json.loads((out / "sweep.json").read_text())
    assert document["spec"]["grid"] == {"Kd": [400.0, 1000.0, 1600.0], "alpha": [0.8, 1.0],
                                        "command_delay": [0.0, 0.004]}
    assert document["spec"]["set"] == {"beta_N": "25"}
    assert document["base"]["values"]["beta_N"] == 25.0 and len(document["base_digest"]) == 16
    assert document["duration_s"] == 0.25 and document["interrupted"] is False
    assert document["versions"]["numpy"] and document["versions"]["distributed"]
    assert document["stability_limits"]["chatter_force"] == 0.05
    assert set(document["parameters"]) == set(PARAMETERS)
    totals = document["totals"]
    assert totals["points"] == totals["points_done"] == totals["computed_now"] == 12
    assert sum(totals["verdicts"].values()) == 12 and totals["failed"] == 0
    assert totals["verdicts"] == {v: sum(r["verdict"] == v for r in rows) for v in VERDICTS}
    for name in ("map_Kd_alpha.png", "map_Kd_command_delay.png", "map_alpha_command_delay.png"):
        assert (out / name).read_bytes()[:8] == PNG
    assert cli.main(["--out", str(out), "--plot-only", "--metric", "peak_torque_Nm",
                     "--fix", "command_delay=0"]) == 0
    assert (out / "map_Kd_alpha_command_delay=0.0.png").read_bytes()[:8] == PNG
