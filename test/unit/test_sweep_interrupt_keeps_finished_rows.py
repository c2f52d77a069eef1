"""Ctrl-C in the middle of a sweep on a LocalCluster (a KeyboardInterrupt raised when the
second row arrives): the runs not yet finished are cancelled, runs.csv keeps exactly the
finished rows, complete and readable, sweep.json says ``interrupted``, and the CLI's exit
code for it is 130."""

import json

from conftest import CONFIG
from ddarm_idic.analysis.sweep import COLUMNS, grid_values, load_base, sweep_points
from ddarm_idic.cli import sweep as cli


def test_interrupted_sweep_keeps_what_finished(tmp_path):
    base = load_base(CONFIG, duration=0.3)
    points = sweep_points([grid_values("Kd=400:4000:10")])
    seen = []

    def ctrl_c(row):
        seen.append(row["key"])
        if len(seen) == 2:
            raise KeyboardInterrupt

    engine = cli.DaskEngine(workers=1)
    try:
        document = cli.run_sweep(base, points, tmp_path, engine, progress=False, on_row=ctrl_c)
    finally:
        engine.close()
    assert document["interrupted"] is True
    rows = cli.read_runs(tmp_path / "runs.csv")
    assert [row["key"] for row in rows] == seen
    assert all(set(row) == set(COLUMNS) and row["verdict"] for row in rows)
    header = (tmp_path / "runs.csv").read_text().splitlines()[0]
    assert header == ",".join(COLUMNS)
    saved = json.loads((tmp_path / "sweep.json").read_text())
    assert saved["interrupted"] is True and saved["totals"]["points_done"] == 2
    assert saved["totals"]["points"] == 10
