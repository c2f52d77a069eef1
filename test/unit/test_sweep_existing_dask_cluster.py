"""``sweep --scheduler ADDRESS`` on an existing Dask cluster: a ``dask scheduler`` and a
``dask worker`` started as processes on 127.0.0.1 run the sweep (exit 0, sweep.json names
the scheduler), and the rows are those of a serial run of the same points, to the bit
(``--scheduler-file`` finds the same cluster)."""

import json

import pytest

from conftest import CONFIG
from dask_processes import DaskProcesses
from ddarm_idic.analysis.sweep import COLUMNS
from ddarm_idic.cli import sweep as cli

GRID = ["--grid", "Kd=600,2400", "--grid", "command_delay=0,0.004", "--duration", "0.3",
        "--no-progress", "--params-file", str(CONFIG)]


@pytest.fixture
def cluster(tmp_path):
    procs = DaskProcesses(tmp_path)
    try:
        procs.start_scheduler()
        procs.start_worker("w1")
        procs.wait_for_workers(1)
        yield procs
    finally:
        procs.close()


def rows(out):
    return {row["key"]: [row[c] for c in COLUMNS if c != "run_wall_s"]
            for row in cli.read_runs(out / "runs.csv")}


def test_sweep_through_an_existing_scheduler(tmp_path, cluster):
    assert cli.main(["--scheduler", cluster.address, "--out", str(tmp_path / "remote"),
                     *GRID]) == 0, cluster.log("w1")
    document = json.loads((tmp_path / "remote" / "sweep.json").read_text())
    assert document["engine"] == {"kind": "scheduler", "workers": 1, "address": cluster.address}
    assert document["totals"]["points_done"] == 4 and document["interrupted"] is False
    assert cli.main(["--scheduler-file", str(cluster.scheduler_file),
                     "--out", str(tmp_path / "by_file"), *GRID]) == 0
    assert cli.main(["--serial", "--out", str(tmp_path / "serial"), *GRID]) == 0
    remote = rows(tmp_path / "remote")
    assert len(remote) == 4
    assert remote == rows(tmp_path / "serial") == rows(tmp_path / "by_file")


def test_unreachable_scheduler_exits_2(tmp_path, capsys):
    # nothing listens on port 9 (discard): the connection is refused until the timeout
    assert cli.main(["--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "2",
                     "--out", str(tmp_path / "x"), *GRID]) == 2
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err
