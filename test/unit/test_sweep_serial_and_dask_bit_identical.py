"""A run is a pure function of its point: four points (a driver delay with latency
compensation, a heavier plant with a payload, another law, a stiffer contact) give the same
runs.csv rows, to the last bit of every metric, run serially in this process and on a Dask
LocalCluster of two worker processes (only ``run_wall_s`` differs)."""

import pytest

from ddarm_idic.analysis.sweep import COLUMNS, load_base
from ddarm_idic.cli.sweep import DaskEngine, SerialEngine, _cell, read_runs, run_sweep
from conftest import CONFIG

POINTS = [
    {"Kd": 900.0, "command_delay": 0.004, "latency_compensation": True},
    {"Kd": 3000.0, "link_mass_scale": 1.2, "payload_mass": 0.5},
    {"Kd": 900.0, "controller_law": "identity_weighting"},
    {"Kd": 1500.0, "wall_stiffness": 2e6, "alpha": 1.0},
]
DURATION = 0.4  # s: short runs; the same arithmetic as a long one


def rows_of(out):
    return {row["key"]: [_cell(row[c]) for c in COLUMNS if c != "run_wall_s"]
            for row in read_runs(out / "runs.csv")}


@pytest.fixture(scope="module")
def base():
    return load_base(CONFIG, duration=DURATION)


def test_serial_and_local_cluster_rows_equal(tmp_path, base):
    serial = run_sweep(base, POINTS, tmp_path / "serial", SerialEngine(), progress=False)
    engine = DaskEngine(workers=2)
    try:
        assert engine.workers == 2
        dask = run_sweep(base, POINTS, tmp_path / "dask", engine, progress=False)
    finally:
        engine.close()
    assert serial["totals"]["points_done"] == dask["totals"]["points_done"] == len(POINTS)
    assert dask["engine"]["kind"] == "local" and dask["engine"]["workers"] == 2
    a, b = rows_of(tmp_path / "serial"), rows_of(tmp_path / "dask")
    assert len(a) == len(POINTS) and a == b
