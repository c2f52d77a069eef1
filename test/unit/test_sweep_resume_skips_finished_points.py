"""``--resume`` recomputes nothing that finished: a sweep interrupted after 3 of 6 points
continues with the other 3 (each point in runs.csv once, sorted by run at the end), a
second resume computes nothing; runs.csv is never overwritten without --resume, and a resume
with another parameter file, duration or --set is refused (exit 2, the reason)."""

import json

from conftest import CONFIG
from ddarm_idic.analysis.sweep import grid_values, load_base, point_key, sweep_points
from ddarm_idic.cli import sweep as cli

ARGS = ["--serial", "--no-progress", "--grid", "Kd=500,1500,2500", "--grid", "alpha=0.8,1",
        "--duration", "0.2", "--params-file", str(CONFIG)]


def test_resume_after_interrupt(tmp_path, capsys, monkeypatch):
    base = load_base(CONFIG, duration=0.2)
    points = sweep_points([grid_values("Kd=500,1500,2500"), grid_values("alpha=0.8,1")])
    count = []

    def stop_after_three(row):
        count.append(row)
        if len(count) == 3:
            raise KeyboardInterrupt

    first = cli.run_sweep(base, points, tmp_path, cli.SerialEngine(), progress=False,
                          on_row=stop_after_three)
    assert first["interrupted"] and first["totals"]["points_done"] == 3
    done = {row["key"] for row in cli.read_runs(tmp_path / "runs.csv")}

    computed = []
    real = cli.S.run_point
    def counted(b, p):
        computed.append(point_key(p))
        return real(b, p)

    monkeypatch.setattr(cli.S, "run_point", counted)
    assert cli.main(["--out", str(tmp_path), "--resume", *ARGS]) == 0
    assert len(computed) == 3 and not done & set(computed)
    rows = cli.read_runs(tmp_path / "runs.csv")
    assert sorted(row["key"] for row in rows) == sorted(point_key(p) for p in points)
    assert [row["run"] for row in rows] == list(range(6))  # sorted at the end
    totals = json.loads((tmp_path / "sweep.json").read_text())["totals"]
    assert totals["computed_now"] == 3 and totals["skipped_as_done"] == 3

    computed.clear()
    assert cli.main(["--out", str(tmp_path), "--resume", *ARGS]) == 0
    assert computed == []

    capsys.readouterr()
    assert cli.main(["--out", str(tmp_path), *ARGS]) == 2
    assert "--resume to continue it" in capsys.readouterr().err
    for other in (["--set", "beta_N=30"], ["--duration", "0.3"]):
        assert cli.main(["--out", str(tmp_path), "--resume", *ARGS, *other]) == 2
        assert "another parameter file, duration or --set" in capsys.readouterr().err
    assert len(cli.read_runs(tmp_path / "runs.csv")) == 6  # nothing lost on the way
