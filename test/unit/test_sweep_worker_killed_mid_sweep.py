"""A Dask worker killed (SIGKILL) in the middle of a sweep: the scheduler gives its runs to
the other worker, the sweep completes (exit status 0 of run_sweep's document: nothing failed)
and runs.csv has every point exactly once."""

import os
import signal

from conftest import CONFIG
from dask_processes import DaskProcesses
from ddarm_idic.analysis.sweep import grid_values, load_base, point_key, sweep_points
from ddarm_idic.cli.sweep import DaskEngine, read_runs, run_sweep


def test_sweep_survives_a_killed_worker(tmp_path):
    procs = DaskProcesses(tmp_path)
    base = load_base(CONFIG, duration=0.6)
    points = sweep_points([grid_values("Kd=500:3000:4"), grid_values("alpha=0.7,0.9")])
    try:
        procs.start_scheduler()
        victim = procs.start_worker("victim")
        procs.start_worker("survivor")
        procs.wait_for_workers(2)
        engine = DaskEngine(address=procs.address)
        after_kill = []

        def on_row(row):
            if victim.poll() is None:
                os.kill(victim.pid, signal.SIGKILL)
                victim.wait()
            else:
                after_kill.append(row["key"])

        try:
            document = run_sweep(base, points, tmp_path / "out", engine, progress=False,
                                 on_row=on_row)
        finally:
            engine.close()
    finally:
        procs.close()
    assert victim.returncode == -signal.SIGKILL
    assert after_kill, "no run finished after the kill"
    keys = [row["key"] for row in read_runs(tmp_path / "out" / "runs.csv")]
    assert sorted(keys) == sorted(point_key(p) for p in points)  # each point once
    assert document["totals"]["failed"] == 0 and document["interrupted"] is False
