"""`sweep`: the ROS-free scenario of a parameter file over a grid or a random sample of
parameters, on Dask; one row per run with its metrics and stability verdict (docs/tuning.md).

    sweep --params-file config/ddarm_idic.yaml --grid Kd=300:6000:12 \\
          --grid alpha=0.5,0.8,0.95 --grid command_delay=0,0.002,0.004 --out DIR

Points: ``--grid NAME=a:b:n`` (n values, ``a:b:n:log`` log-spaced) or ``NAME=v1,v2,...``, the
product of all grids; ``--random NAME=a:b`` (``a:b:log``, ``v1,v2``) drawn ``--samples N``
times per grid point from ``--seed``; ``--set NAME=VALUE`` changes the file's value for every
run.  NAME: any of :data:`ddarm_idic.analysis.sweep.PARAMETERS` (``sweep --list``).

Work: a Dask ``LocalCluster`` of ``--workers`` processes on this machine (default: one per
core), ``--scheduler ADDRESS`` (or ``--scheduler-file FILE``) for an existing Dask cluster,
``--serial`` for this process alone.  Every finished run is appended to ``DIR/runs.csv`` at
once; Ctrl-C cancels the rest and keeps what finished, ``--resume`` skips every point already
in runs.csv (same parameter file, duration and --set: sweep.json says).  At the end
``DIR/sweep.json`` (the grid, the base, versions, totals), runs.csv sorted by run, and
``DIR/map_X_Y.png`` for every pair of swept parameters (verdict and ``--metric``, the file's
point marked; the others fixed with ``--fix NAME=VALUE``, named in the file name as
``map_X_Y_NAME=VALUE.png``, or the worst of them).
``sweep --out DIR --plot-only`` draws the maps again from runs.csv.

Exit codes: 0 done, 1 some runs failed (not numerically: the reason is printed; --resume
retries them), 2 bad input, 130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import os
import platform
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np

from ddarm_idic.analysis import stability
from ddarm_idic.analysis import sweep as S

RUNS = "runs.csv"
DOCUMENT = "sweep.json"


# ----------------------------------------------------------------------------- runs.csv


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return str(value)


def parse_cell(text: str):
    """A runs.csv cell back to a value: '' None, true/false, a number, else the text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text) if text.lstrip("-").isdigit() else float(text)
    except ValueError:
        return text


def read_runs(path: Path) -> list:
    """The rows of a runs.csv as dicts of values; SweepError if it is not one of ours."""
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        if header is None:
            return []
        if tuple(header) != S.COLUMNS:
            raise S.SweepError(f"{path} has other columns than this sweep writes "
                               "(another version?): use another --out")
        rows = []
        for line in reader:
            if len(line) != len(header):  # a row cut short by a crash mid-write
                continue
            rows.append({key: parse_cell(text) for key, text in zip(header, line)})
        return rows


class RunsFile:
    """runs.csv, appended to and flushed row by row."""

    def __init__(self, path: Path):
        self.path = path
        fresh = not path.exists() or path.stat().st_size == 0
        self._handle = open(path, "a", newline="")
        self._writer = csv.writer(self._handle)
        if fresh:
            self._writer.writerow(S.COLUMNS)
            self._handle.flush()

    def append(self, row: dict):
        self._writer.writerow([_cell(row.get(key)) for key in S.COLUMNS])
        self._handle.flush()
        os.fsync(self._handle.fileno())

    def close(self):
        self._handle.close()


def sort_runs(path: Path):
    """runs.csv sorted by run (then key), written beside and renamed over it."""
    rows = read_runs(path)
    rows.sort(key=lambda row: (row["run"] if row["run"] is not None else -1, row["key"]))
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(S.COLUMNS)
        for row in rows:
            writer.writerow([_cell(row.get(key)) for key in S.COLUMNS])
    os.replace(tmp, path)


# ----------------------------------------------------------------------------- engines


class Progress:
    """A progress line on stderr: redrawn on a terminal, every 10 % otherwise."""

    def __init__(self, total: int, enabled: bool = True, stream=None):
        self.total, self.done, self.enabled = total, 0, enabled
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.verdicts = {v: 0 for v in stability.VERDICTS}
        self.started = time.monotonic()
        self._shown = -1

    def update(self, row: dict):
        self.done += 1
        if row.get("verdict") in self.verdicts:
            self.verdicts[row["verdict"]] += 1
        if not self.enabled or self.total == 0:
            return
        tenth = self.done * 10 // self.total
        if not self.tty and tenth == self._shown and self.done != self.total:
            return
        self._shown = tenth
        elapsed = time.monotonic() - self.started
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        width = 24
        bar = "#" * (width * self.done // self.total)
        counts = " ".join(f"{n} {v}" for v, n in self.verdicts.items())
        text = (f"[{bar:<{width}}] {self.done}/{self.total} runs, {counts}, "
                f"{rate:.2f} runs/s, ETA {eta:.0f} s")
        self.stream.write(("\r" + text + ("\n" if self.done == self.total else ""))
                          if self.tty else text + "\n")
        self.stream.flush()

    def close(self):
        if self.enabled and self.tty and self.done != self.total:
            self.stream.write("\n")


class SerialEngine:
    """The runs one after another in this process."""

    kind = "serial"
    workers = 1

    def describe(self) -> str:
        return "serially in this process"

    def run(self, base, jobs, on_result):
        for index, point in jobs:
            try:
                row = S.run_point(base, point)
            except Exception as exc:  # noqa: BLE001  a failed run is reported, the rest go on
                on_result(index, None, exc)
            else:
                on_result(index, row, None)

    def close(self):
        pass


class DaskEngine:
    """The runs on a Dask cluster: a LocalCluster of ``workers`` processes (one thread
    each: a run is one core's work, and a process has its own model data), or the
    scheduler at ``address``.  A worker lost mid-run has its runs recomputed elsewhere by the
    scheduler (each point's result still arrives once)."""

    def __init__(self, workers: int | None = None, address: str | None = None,
                 scheduler_file: str | None = None, timeout: float = 30.0):
        import logging

        from dask.distributed import Client, LocalCluster

        self.cluster = None
        if address or scheduler_file:
            self.kind = "scheduler"
            self.client = Client(address, scheduler_file=scheduler_file, timeout=f"{timeout}s")
            self.address = self.client.scheduler.address
        else:
            self.kind = "local"
            # the worker processes start with Ctrl-C ignored (inherited): this process stops
            # them when a terminal's Ctrl-C reaches the whole process group
            main = threading.current_thread() is threading.main_thread()
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
            try:
                self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                            processes=True, dashboard_address=None,
                                            silence_logs=logging.ERROR)
            finally:
                if main:
                    signal.signal(signal.SIGINT, previous)
            self.client = Client(self.cluster)
            self.address = self.cluster.scheduler_address
        self.workers = len(self.client.scheduler_info(n_workers=-1)["workers"])

    def describe(self) -> str:
        where = "a LocalCluster" if self.kind == "local" else f"the scheduler {self.address}"
        return f"on {where}, {self.workers} worker(s)"

    def run(self, base, jobs, on_result):
        from dask.distributed import as_completed

        shared = self.client.scatter(base, broadcast=True)
        futures = {}
        for index, point in jobs:
            future = self.client.submit(S.run_point, shared, point, pure=False,
                                        key=f"sweep-run-{index}-{_short(point)}")
            futures[future] = index
        try:
            for future in as_completed(futures):
                index = futures[future]
                try:
                    row = future.result()
                except Exception as exc:  # noqa: BLE001  reported, the others go on
                    on_result(index, None, exc)
                else:
                    on_result(index, row, None)
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                self.client.cancel(pending)

    def close(self):
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


def _short(point) -> str:
    return hashlib.sha1(S.point_key(point).encode()).hexdigest()[:12]


# ----------------------------------------------------------------------------- the sweep


def versions() -> dict:
    import importlib.metadata as md

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in ("ddarm_idic", "numpy", "pin", "numba", "dask", "distributed", "scipy"):
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            out[name] = None
    return out


def run_sweep(base, points, out: Path, engine, resume: bool = False, progress: bool = True,
              on_row=None, spec: dict | None = None) -> dict:
    """Run ``points`` over ``base`` with ``engine`` into ``out``; returns sweep.json's content.

    ``on_row(row)`` is called after each row is written (a KeyboardInterrupt raised there
    is a Ctrl-C).  With ``resume`` the points already in runs.csv are not run again."""
    out.mkdir(parents=True, exist_ok=True)
    runs_path, doc_path = out / RUNS, out / DOCUMENT
    digest = base.digest()
    finished = set()
    if runs_path.exists() and runs_path.stat().st_size:
        if not resume:
            raise S.SweepError(f"{runs_path} exists: --resume to continue it, or another --out")
        previous = json.loads(doc_path.read_text()) if doc_path.exists() else {}
        if previous.get("base_digest") != digest:
            raise S.SweepError(f"{runs_path} was made from another parameter file, duration or "
                               "--set (sweep.json's base differs): use another --out")
        finished = {row["key"] for row in read_runs(runs_path)}
    keys = [S.point_key(point) for point in points]
    jobs = [(i, point) for i, (point, key) in enumerate(zip(points, keys)) if key not in finished]
    document = {
        "params_file": base.source, "duration_s": base.duration, "base_digest": digest,
        "base": base.document(), "spec": spec or {}, "points": len(points),
        "engine": {"kind": engine.kind, "workers": engine.workers,
                   "address": getattr(engine, "address", None)},
        "versions": versions(), "stability_limits": stability.limits_document(),
        "definitions": stability.STABILITY_METRICS,
        "parameters": {name: {"unit": p.unit, "description": p.description}
                       for name, p in S.PARAMETERS.items()},
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "finished": None,
        "interrupted": None,  # null while it runs (a killed sweep leaves it so)
    }
    doc_path.write_text(json.dumps(document, indent=2, default=repr))  # what --resume checks
    bar = Progress(len(jobs), progress)
    failures = []
    runs = RunsFile(runs_path)
    started, cpu = time.monotonic(), 0.0
    interrupted = False

    def on_result(index, row, error):
        nonlocal cpu
        if error is not None:
            failures.append((index, f"{type(error).__name__}: {error}"))
            print(f"\nsweep: run {index} {keys[index]} failed: {type(error).__name__}: {error}",
                  file=sys.stderr)
            return
        row["run"] = index
        runs.append(row)
        cpu += row.get("run_wall_s") or 0.0
        bar.update(row)
        if on_row is not None:
            on_row(row)

    try:
        engine.run(base, jobs, on_result)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        runs.close()
        bar.close()
    wall = time.monotonic() - started
    rows = read_runs(runs_path)
    wanted = set(keys)
    in_sweep = [row for row in rows if row["key"] in wanted]
    verdicts = {v: sum(1 for row in in_sweep if row["verdict"] == v) for v in stability.VERDICTS}
    document.update({
        "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "interrupted": interrupted,
        "totals": {
            "points": len(points), "rows_in_runs_csv": len(rows),
            "points_done": len({row["key"] for row in in_sweep}),
            "computed_now": bar.done, "skipped_as_done": len(points) - len(jobs),
            "failed": len(failures), "verdicts": verdicts, "wall_s": wall,
            "runs_per_s": bar.done / wall if wall > 0 else None,
            "run_wall_s_sum": cpu,
        },
        "failures": [{"run": i, "key": keys[i], "error": e} for i, e in failures],
    })
    doc_path.write_text(json.dumps(document, indent=2, default=repr))
    if not interrupted:
        sort_runs(runs_path)
    return document


# ----------------------------------------------------------------------------- command line


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sweep", description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="parameters:\n" + "\n".join(
                                         f"  {p.name:<22}{p.unit:<7}{p.description}"
                                         for p in S.PARAMETERS.values()))
    parser.add_argument("--params-file", type=Path, default=None,
                        help="the nodes' parameter file (default: the package's "
                             "config/ddarm_idic.yaml)")
    parser.add_argument("--grid", action="append", default=[], metavar="NAME=SPEC",
                        help="a:b:n, a:b:n:log or v1,v2,...; the points are the product")
    parser.add_argument("--random", action="append", default=[], metavar="NAME=SPEC",
                        help="a:b (uniform), a:b:log or v1,v2,...; --samples draws per grid point")
    parser.add_argument("--samples", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0, help="of the random draws (default 0)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="the file's value replaced for every run")
    parser.add_argument("--duration", type=float, default=None,
                        help="s of sim time per run (default: the path's duration)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for runs.csv, sweep.json and the maps (required)")
    engine = parser.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=int, default=None,
                        help="LocalCluster worker processes (default: one per core)")
    engine.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")
    engine.add_argument("--scheduler-file", default=None, metavar="FILE",
                        help="... or its scheduler file (dask scheduler --scheduler-file)")
    engine.add_argument("--serial", action="store_true", help="no Dask: this process only")
    parser.add_argument("--connect-timeout", type=float, default=30.0,
                        help="s to reach --scheduler before giving up (default 30)")
    parser.add_argument("--resume", action="store_true",
                        help="continue DIR/runs.csv: skip the points it has")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--metric", default="contact_peak_force_N",
                        help="the metric of the maps' second panel (a runs.csv column)")
    parser.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                        help="maps: only the runs with this value (else the worst of them)")
    parser.add_argument("--plot-only", action="store_true",
                        help="draw the maps of DIR/runs.csv again; run nothing")
    parser.add_argument("--list", action="store_true", help="print the parameters and exit")
    return parser


def _assignments(specs, what) -> dict:
    out = {}
    for spec in specs:
        name, sep, value = spec.partition("=")
        if not sep or not name.strip():
            raise S.SweepError(f"{what} {spec!r}: expected NAME=VALUE")
        if name.strip() in out:
            raise S.SweepError(f"{what} {name.strip()} given twice")
        out[name.strip()] = value.strip()
    return out


def _plot(out: Path, args, base_values: dict, swept: list) -> list:
    from ddarm_idic.analysis import sweep_maps

    rows = read_runs(out / RUNS)
    document = json.loads((out / DOCUMENT).read_text())
    fixed = ", ".join(f"{k} = {v}" for k, v in document["spec"].get("set", {}).items())
    title = (f"{Path(document['params_file']).name}, {document['duration_s']:g} s runs"
             + (f", {fixed}" if fixed else ""))
    fix = S.check_point(_assignments(args.fix, "--fix"))
    written = []
    for i, x in enumerate(swept):
        for y in swept[i + 1:]:
            if x in fix or y in fix:
                continue
            where = "".join(f"_{k}={_cell(v)}" for k, v in fix.items())
            path = out / f"map_{x}_{y}{where}.png"
            sweep_maps.write_map(rows, x, y, args.metric, path, paper=base_values, fix=fix,
                                 title=title)
            written.append(path)
    return written


def _swept(rows) -> list:
    """The parameters that take more than one value in ``rows`` (runs.csv order)."""
    return [name for name in S.PARAMETERS if len({row[name] for row in rows}) > 1]


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.list:
        for p in S.PARAMETERS.values():
            print(f"{p.name:<22}{p.unit:<7}{p.description}")
        return 0
    if args.out is None:
        parser.error("--out DIR is required")
    try:
        if args.plot_only:
            document = json.loads((args.out / DOCUMENT).read_text())
            rows = read_runs(args.out / RUNS)
            for path in _plot(args.out, args, document["base"]["values"], _swept(rows)):
                print(f"wrote {path}")
            return 0
        if args.workers is not None and args.workers < 1:
            raise S.SweepError("--workers must be at least 1")
        if args.samples < 0:
            raise S.SweepError("--samples must be >= 0")
        params = args.params_file
        if params is not None and not params.is_file():
            raise S.SweepError(f"parameter file '{params}' does not exist")
        from ddarm_idic.core.model import default_config_path

        fixed = _assignments(args.set, "--set")
        base = S.load_base(params or default_config_path(), args.duration, fixed)
        grid = [S.grid_values(spec) for spec in args.grid]
        random = [S.random_spec(spec) for spec in args.random]
        clash = sorted(set(fixed) & {name for name, _ in grid + random})
        if clash:
            raise S.SweepError(f"{', '.join(clash)}: both --set and swept")
        points = S.sweep_points(grid, random, args.samples, args.seed)
        for point in points:  # every point builds (a bad combination is found before any run)
            S.build(base, point)
        args.out.mkdir(parents=True, exist_ok=True)
    except S.SweepError as exc:
        print(f"sweep: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"sweep: {exc}", file=sys.stderr)
        return 2
    spec = {"grid": {name: values for name, values in grid}, "random": args.random,
            "samples": args.samples, "seed": args.seed, "set": fixed,
            "command": ["sweep", *(argv if argv is not None else sys.argv[1:])]}
    if args.serial:
        engine = SerialEngine()
    else:
        try:
            engine = DaskEngine(args.workers or min(os.cpu_count() or 1, len(points)),
                                args.scheduler, args.scheduler_file, args.connect_timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            print(f"sweep: cannot reach the Dask scheduler: {exc}", file=sys.stderr)
            return 2
    print(f"sweep of {base.source}: {len(points)} points, {base.duration:g} s each, "
          f"{engine.describe()} -> {args.out}", flush=True)
    try:
        document = run_sweep(base, points, args.out, engine, resume=args.resume,
                             progress=not args.no_progress, spec=spec)
    except S.SweepError as exc:
        print(f"sweep: {exc}", file=sys.stderr)
        return 2
    finally:
        engine.close()
    totals = document["totals"]
    verdicts = ", ".join(f"{n} {v}" for v, n in totals["verdicts"].items())
    print(f"{totals['points_done']}/{totals['points']} points done ({verdicts}); computed "
          f"{totals['computed_now']} in {totals['wall_s']:.1f} s "
          f"({totals['runs_per_s'] or 0.0:.2f} runs/s), {totals['skipped_as_done']} already "
          f"done, {totals['failed']} failed -> {args.out / RUNS}")
    if document["interrupted"]:
        print(f"interrupted: the finished runs are in {args.out / RUNS}; --resume continues",
              file=sys.stderr)
        return 130
    swept = [name for name in S.PARAMETERS if name in spec["grid"] or
             any(r.startswith(name + "=") for r in args.random)]
    try:
        for path in _plot(args.out, args, base.values, swept):
            print(f"wrote {path}")
    except S.SweepError as exc:
        print(f"sweep: maps: {exc}", file=sys.stderr)
    return 1 if totals["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
