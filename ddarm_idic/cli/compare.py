"""`compare --out DIR`: the paper scenario under each control law, side by side.

Runs the paper's scenario (section 5: the circle into the wall at x = 0.65 m) with the
ROS-free core (:func:`ddarm_idic.core.scenario.run_scenario`) once per law of
:data:`ddarm_idic.core.laws.LAWS`, in ``--jobs`` parallel processes, or with ``--nodes``
through the ROS 2 nodes (:func:`nodes_run`: ``bringup`` in lockstep with the controller's
``controller_law`` set, one recorded bag per law, the laws one after another), and writes
to DIR:

* ``comparison.json``: ``{"controllers": {law: {metric: value}}}`` (:data:`METRICS`, plus
  the run's contact times, the null error before contact and in the law's own frame);
* ``comparison.png``: one sheet of overlays, one colour per law, contact shaded
  (:func:`ddarm_idic.analysis.figures.write_comparison_figure`);
* ``comparison.md``: the table printed on stdout.

The same sheet and numbers come from recorded bags with ``analyze --compare BAG ...``
(:func:`comparison_run_from_signals`): every figure is computed from a
:class:`ComparisonRun`, whatever produced it.

The null velocity error is one common measure for every law (docs/why_idic.md):
||q_h' - q_hd'||_H, the H-norm of the homogeneous joint velocity in the IDIC frame (W = H)
against the manipulability reference (:func:`ddarm_idic.core.laws.null_velocity_error_h`),
in sqrt(J).  Contact is where |f| > ``CONTACT_THRESHOLD_N``; "before contact" the samples
before the first contact, "in contact" those from the first to the last, "after impact"
the first ``IMPACT_WINDOW_S`` of contact (the metrics: :mod:`ddarm_idic.analysis.comparison`).

``--nodes`` also writes, per law, ``DIR/bags/LAW`` (the bag, replaced when it exists) and
``DIR/nodes/LAW/`` (``params.yaml``: the parameter file given to bringup, ``bringup.log``,
bringup's ``metrics_nodes.json``).  The node runs use ``$ROS_DOMAIN_ID``, else
:data:`NODES_DOMAIN_ID` (``make demo``'s, which the tests never take), and discovery on
this host unless ``ROS_AUTOMATIC_DISCOVERY_RANGE`` says otherwise.

Exit codes: 0 done, 1 a node run failed, 2 bad input (unknown law, bad --jobs, unwritable
--out, missing parameter file).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import yaml

from ddarm_idic.analysis.comparison import (  # noqa: F401  re-exported: compare's library part
    CONTACT_THRESHOLD_N,
    IMPACT_WINDOW_S,
    METRICS,
    ComparisonRun,
    comparison_document,
    comparison_metrics,
    comparison_run_from_scenario,
    comparison_run_from_signals,
    format_table,
    null_velocity_errors,
    run_window,
)
from ddarm_idic.contract import topics as T
from ddarm_idic.core.laws import LAW_DESCRIPTIONS, LAWS

#: compare --nodes: the ROS domain when ROS_DOMAIN_ID is unset (make demo's DEMO_ROS_DOMAIN_ID,
#: which test/conftest.py never takes)
NODES_DOMAIN_ID = 77
#: compare --nodes: sim time run past the path start + --duration (make demo runs 6.6 s of sim
#: time for the 0.5 s start delay and the 6 s path)
NODES_TAIL_S = 0.1
#: the topics of a bag the comparison reads (analysis.recompute)
ANALYSED_TOPICS = (T.JOINT_STATES.name, T.WRENCH.name, T.REFERENCE.name)


# ----------------------------------------------------------------------------- sources of runs


def core_run(law: str, duration: float = 6.0) -> ComparisonRun:
    """The paper scenario under ``law`` with the ROS-free core (one worker's job)."""
    from ddarm_idic.core.model import load_arm_model
    from ddarm_idic.core.scenario import ScenarioConfig, run_scenario

    started = time.process_time()
    arm = load_arm_model()
    config = ScenarioConfig(law=law, duration=duration)
    result = run_scenario(arm, config)
    run = comparison_run_from_scenario(arm, result, law, config.gains.kappa)
    run.cpu_s = time.process_time() - started
    return run


class NodeRunError(RuntimeError):
    """A node run of ``compare --nodes`` failed (bringup's exit code, a bag that cannot be read)."""


class _QuotedStrings(yaml.SafeDumper):
    """Every string double-quoted: a bare ``y`` (a task axis) is a bool to the ROS YAML parser."""


_QuotedStrings.add_representer(
    str, lambda dumper, value: dumper.represent_scalar("tag:yaml.org,2002:str", value, style='"'))


def node_parameters(config: Path, law: str, target: Path) -> dict:
    """Write ``config`` with ``idic_controller.controller_law: law`` to ``target`` (the
    parameter file of one node run); return its content."""
    document = yaml.safe_load(Path(config).read_text())
    document["idic_controller"]["ros__parameters"]["controller_law"] = law
    text = yaml.dump(document, Dumper=_QuotedStrings, sort_keys=False)
    if yaml.safe_load(text) != document:  # nothing lost on the way
        raise NodeRunError(f"cannot write the parameter file {target}")
    target.write_text(text)
    return document


def node_environment() -> dict:
    """The environment of a node run: its own ROS domain, discovery on this host (module
    docstring)."""
    env = dict(os.environ)
    if not env.get("ROS_DOMAIN_ID"):
        env["ROS_DOMAIN_ID"] = str(NODES_DOMAIN_ID)
    if not env.get("ROS_AUTOMATIC_DISCOVERY_RANGE"):
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


def _run_bringup(cmd, env, log_path: Path, timeout: float) -> int:
    """bringup's exit code; on a timeout or Ctrl-C bringup is asked to stop its nodes (SIGINT)
    and waited for, so that no node outlives the comparison."""
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL, stdout=log,
                                stderr=subprocess.STDOUT)
        try:
            return proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=60.0)
            except subprocess.TimeoutExpired:
                proc.terminate()
                proc.wait()
            raise NodeRunError(f"bringup did not finish within {timeout:.0f} s; see {log_path}")
        except KeyboardInterrupt:
            if proc.poll() is None:  # a terminal's Ctrl-C reached bringup too; another signal is
                proc.send_signal(signal.SIGINT)  # harmless, and needed when only we were told
            proc.wait()
            raise


def recorder_losses(summary: dict | None) -> int | None:
    """Messages the recorder lost on the topics the comparison reads (:data:`ANALYSED_TOPICS`;
    a lost /clock sample changes nothing), None without a recorder summary."""
    if not summary or "topics" not in summary:
        return None
    topics = summary["topics"]
    return int(sum(topics[name].get("lost") or 0 for name in ANALYSED_TOPICS if name in topics))


def nodes_run(law: str, duration: float = 6.0, out: Path = Path("."), config: Path | None = None,
              rate: float = 1000.0) -> ComparisonRun:
    """The paper scenario under ``law`` through the ROS 2 nodes, analysed from its bag.

    ``bringup --mode lockstep --record DIR/bags/LAW`` with ``controller_law: LAW`` in a copy
    of ``config`` (the package's parameter file by default), for the trajectory's start
    delay + ``duration`` + :data:`NODES_TAIL_S` of sim time; then the bag read as
    ``analyze --compare`` reads it (joint states at ``rate``,
    :func:`comparison_run_from_signals`), limited to the core run's window, path times
    [0, ``duration``) (:func:`run_window`: without the rest before the path and the tail).
    bringup's own figures (the controller's 250 Hz task error before contact, the
    simulator's peak force) join the row as ``nodes_…``.
    """
    from ddarm_idic.core.model import default_config_path, load_arm_model
    from ddarm_idic.analysis.run_metrics import AnalysisError, recompute
    from ddarm_idic.bag.reading import BagReadError, read_run
    from ddarm_idic.cli.bringup import find_executable_dir

    out = Path(out)
    run_dir, bag = out / "nodes" / law, out / "bags" / law
    run_dir.mkdir(parents=True, exist_ok=True)
    if bag.exists():  # the recorder never overwrites a bag: this folder is compare's own output
        shutil.rmtree(bag)
    bag.parent.mkdir(parents=True, exist_ok=True)
    params = node_parameters(config or default_config_path(), law, run_dir / "params.yaml")
    ctl = params["idic_controller"]["ros__parameters"]
    sim_time = params["trajectory"]["ros__parameters"]["start_delay"] + duration + NODES_TAIL_S
    bringup = find_executable_dir(("bringup",)) / "bringup"
    cmd = [str(bringup), "--params-file", str(run_dir / "params.yaml"), "--mode", "lockstep",
           "--duration", repr(float(sim_time)), "--record", str(bag), "--out", str(run_dir)]
    log = run_dir / "bringup.log"
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    code = _run_bringup(cmd, node_environment(), log, timeout=600.0 + 30.0 * sim_time)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if code != 0:
        tail = "".join(log.read_text(errors="replace").splitlines(keepends=True)[-15:])
        raise NodeRunError(f"bringup for {law} exited with code {code} (log {log}):\n{tail}")
    figures = json.loads((run_dir / "metrics_nodes.json").read_text())
    try:
        arm = load_arm_model(ctl["urdf_path"] or None, ee_frame=ctl["ee_frame"],
                             task_axes=list(ctl["task_axes"]), gravity=list(ctl["gravity"]))
        data = read_run(bag, arm.joint_names, period=1.0 / rate, progress=False)
        sig = recompute(data, arm, kappa=ctl["kappa"], weighting="inertia",
                        contact_threshold=CONTACT_THRESHOLD_N)
    except (BagReadError, AnalysisError) as exc:
        raise NodeRunError(f"the bag of {law} ({bag}): {exc}") from exc
    run = run_window(comparison_run_from_signals(sig, law, source=str(bag)), 0.0, duration)
    error = figures.get("max_free_motion_error_m")
    run.extra = {
        "nodes_max_free_motion_error_mm": error * 1e3 if error is not None else None,
        "nodes_peak_contact_force_N": figures.get("peak_contact_force_N"),
        "nodes_contact_force_at_path_midpoint_N": figures.get("contact_force_at_path_midpoint_N"),
        "recorder_lost_messages": recorder_losses(data.recorder_summary),
    }
    run.cpu_s = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return run


# The ways to produce one run per law; each takes (law, duration, **options).  Core runs go
# to parallel processes; node runs go one after another (each bringup uses both cores).
RUNNERS = {"core": core_run, "nodes": nodes_run}


def run_laws(laws, jobs: int = 2, duration: float = 6.0, runner: str = "core", **options) -> list:
    """One :class:`ComparisonRun` per law, in the order of ``laws``, ``jobs`` at a time
    (node runs: always one at a time; ``options`` go to the runner)."""
    work = RUNNERS[runner]
    if runner == "nodes" or jobs <= 1 or len(laws) <= 1:
        runs = []
        for law in laws:
            runs.append(work(law, duration, **options))
            if runner == "nodes":
                print(f"  {law:<20} through the nodes: {_node_summary(runs[-1])}", flush=True)
        return runs
    # spawn: a fresh interpreter per worker (no forked Pinocchio/numba state), on every platform
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(jobs, len(laws)), mp_context=context) as pool:
        futures = [pool.submit(work, law, duration, **options) for law in laws]
        return [future.result() for future in futures]


def _node_summary(run: ComparisonRun) -> str:
    extra = run.extra
    error, peak = (extra.get("nodes_max_free_motion_error_mm"),
                   extra.get("nodes_peak_contact_force_N"))
    return ((f"max free-motion error {error:.4f} mm" if error is not None else "no task error")
            + (f", peak force {peak:.2f} N" if peak is not None else ", no contact")
            + f" (bringup's figures; {run.cpu_s:.1f} CPU-s)"
            + (f"; WARNING: the recorder lost {extra['recorder_lost_messages']} messages of "
               f"{', '.join(ANALYSED_TOPICS)}" if extra.get("recorder_lost_messages") else ""))


# ----------------------------------------------------------------------------- output


def write_comparison(runs, out: Path, title: str) -> dict:
    """comparison.json, comparison.md and comparison.png in ``out``; returns the document."""
    from ddarm_idic.analysis.figures import write_comparison_figure  # matplotlib only here

    out = Path(out)
    document = comparison_document(runs)
    (out / "comparison.json").write_text(json.dumps(document, indent=2))
    (out / "comparison.md").write_text(format_table(document) + "\n")
    write_comparison_figure(runs, out / "comparison.png", title=title)
    return document


def _laws(text: str) -> list:
    laws = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in laws if name not in LAWS]
    if unknown or not laws:
        raise argparse.ArgumentTypeError(f"unknown law(s) {unknown}; choose from {', '.join(LAWS)}")
    return laws


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="compare", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True,
                        help="folder for comparison.json, comparison.png and comparison.md")
    parser.add_argument("--jobs", type=int, default=2, help="parallel processes (default 2)")
    parser.add_argument("--laws", type=_laws, default=list(LAWS),
                        help=f"comma-separated laws to run (default: all of {','.join(LAWS)})")
    parser.add_argument("--duration", type=float, default=6.0,
                        help="s of sim time from the path start (default 6: the whole circle)")
    parser.add_argument("--nodes", action="store_true",
                        help="run through the ROS 2 nodes (bringup in lockstep, one recorded bag "
                             "per law in DIR/bags, the laws one after another) instead of the core")
    parser.add_argument("--params-file", type=Path, default=None,
                        help="--nodes: parameter file of the nodes (default: the package's "
                             "config/ddarm_idic.yaml); controller_law is set per run")
    parser.add_argument("--rate", type=float, default=1000.0,
                        help="--nodes: Hz of the joint states analysed from each bag "
                             "(default 1000, as analyze)")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.jobs < 1:
        print("compare: --jobs must be at least 1", file=sys.stderr)
        return 2
    if not (args.duration > 0.0):
        print("compare: --duration must be positive", file=sys.stderr)
        return 2
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"compare: cannot create '{args.out}': {exc}", file=sys.stderr)
        return 2
    if args.params_file is not None and not args.params_file.is_file():
        print(f"compare: parameter file '{args.params_file}' does not exist", file=sys.stderr)
        return 2
    if not (args.rate > 0.0):
        print("compare: --rate must be positive", file=sys.stderr)
        return 2
    started, cpu_started = time.monotonic(), time.process_time()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    if args.nodes:
        env = node_environment()
        print(f"running the paper scenario under {len(args.laws)} laws through the ROS 2 nodes "
              f"(bringup, lockstep), one after another, ROS_DOMAIN_ID {env['ROS_DOMAIN_ID']}, "
              f"discovery {env['ROS_AUTOMATIC_DISCOVERY_RANGE']} (load {load:.2f})", flush=True)
        try:
            runs = run_laws(args.laws, 1, args.duration, "nodes", out=args.out,
                            config=args.params_file, rate=args.rate)
        except NodeRunError as exc:
            print(f"compare: {exc}", file=sys.stderr)
            return 1
        title = "Paper scenario under each control law (ROS 2 nodes, recorded bags)"
    else:
        print(f"running the paper scenario under {len(args.laws)} laws with the core, "
              f"{args.jobs} at a time (load {load:.2f})")
        runs = run_laws(args.laws, args.jobs, args.duration)
        for run in runs:
            print(f"  {run.name:<20} {LAW_DESCRIPTIONS[run.name]} ({run.cpu_s:.1f} CPU-s)")
        title = "Paper scenario under each control law (ROS-free core)"
    document = write_comparison(runs, args.out, title=title)
    print(format_table(document))
    children = resource.getrusage(resource.RUSAGE_CHILDREN)  # the workers, joined by now
    cpu = time.process_time() - cpu_started + children.ru_utime + children.ru_stime
    print(f"wrote {args.out / 'comparison.json'}, {args.out / 'comparison.png'} and "
          f"{args.out / 'comparison.md'} in {time.monotonic() - started:.1f} s ({cpu:.1f} CPU-s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
