"""Benchmark 6: sweep throughput, runs/s of the paper scenario serially and on a Dask
LocalCluster of 1 and 2 workers (docs/tuning.md); not part of `make bench`."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from bench.common import write_result
from ddarm_idic.analysis.sweep import grid_values, load_base, sweep_points
from ddarm_idic.cli.sweep import DaskEngine, SerialEngine, run_sweep
from ddarm_idic.core.model import default_config_path


def measure(base, points, make_engine) -> dict:
    started = time.monotonic()
    engine = make_engine()
    ready = time.monotonic()
    try:
        with tempfile.TemporaryDirectory() as out:
            document = run_sweep(base, points, Path(out), engine, progress=False)
    finally:
        engine.close()
    totals = document["totals"]
    return {"start_s": ready - started, "sweep_wall_s": totals["wall_s"],
            "runs_per_s": totals["runs_per_s"], "workers": engine.workers,
            "verdicts": totals["verdicts"]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=12, help="Kd values of the sweep")
    parser.add_argument("--duration", type=float, default=3.4, help="s of sim time per run")
    args = parser.parse_args(argv)
    base = load_base(default_config_path(), duration=args.duration)
    points = sweep_points([grid_values(f"Kd=300:6000:{args.points}")])
    results = {
        "serial": measure(base, points, SerialEngine),
        "local_1_worker": measure(base, points, lambda: DaskEngine(workers=1)),
        "local_2_workers": measure(base, points, lambda: DaskEngine(workers=2)),
    }
    speedup = results["local_2_workers"]["runs_per_s"] / results["local_1_worker"]["runs_per_s"]
    payload = {"points": len(points), "sim_duration_s": args.duration, **results,
               "speedup_2_over_1_worker": speedup}
    path = write_result("sweep", payload)
    for name, r in results.items():
        print(f"sweep {name:<16}: {r['runs_per_s']:.2f} runs/s ({len(points)} runs in "
              f"{r['sweep_wall_s']:.1f} s, start {r['start_s']:.1f} s)")
    print(f"speed-up 2 workers / 1 worker: {speedup:.2f} -> {path}")
    return payload


if __name__ == "__main__":
    main()
