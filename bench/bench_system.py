"""Benchmark 3: the whole system, ``bringup --mode lockstep``, the 6.6 s paper scenario: recorded
in-process (``--record``, the default), recorded over DDS (``--record --record-over-dds``, the
recorder process) and without recording, interleaved; and ``bringup --mode realtime --record``
(issue 22: does a recorded real-time run keep real time).

Per run: wall time, real-time factor (the simulator's: sim time / wall time from the first command
to the end), CPU per process from /proc (whole process, and from the first control tick to the
simulator's end: core-seconds per sim-second without the start-up), peak memory (VmHWM), messages
recorded, the time from start to the first control tick (the first /effort_controller/commands
message seen by this process), the scenario figures, and the load average around the run (the
machine may be shared: CPU per sim-second is the robust figure, the RTF depends on the load).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import threading
import time
from pathlib import Path

import yaml

from bench.common import summary, write_result
from bench.procs import BIN, bench_env, run_logged
from ddarm_idic.bag.reading import read_recorder_summary
from ddarm_idic.contract import topics as T

DURATION = 6.6  # s of sim time: 0.5 s start delay + 6 s path + margin
PROCESSES = ("simulator", "idic_controller", "recorder", "trajectory", "bringup")
#: issue 10's targets, core-seconds per sim-second from the first tick on
CORE_S_PER_SIM_S_TARGETS = {"simulator": 1.0, "idic_controller": 0.25, "recorder": 1.0,
                            "trajectory": 0.05, "bringup": 0.05}
TARGETS = {"real_time_factor_recording": 0.5, "real_time_factor_no_recording": 0.8,
           "start_to_first_control_tick_s": 3.0, "peak_memory_mb_per_process": 300,
           "core_s_per_sim_s": CORE_S_PER_SIM_S_TARGETS}
#: issue 22's targets (recorded runs at real time); the "aim" column of the issue in comments
ISSUE_22_TARGETS = {
    "real_time_factor_recording": 1.0,  # aim 1.5
    "real_time_factor_no_recording": 1.3,  # aim 2.0
    "simulator_core_s_per_sim_s_recording": 0.7,  # aim 0.5
    "all_processes_core_s_per_sim_s_recording": 1.8,  # aim 1.2
    "start_to_first_control_tick_s": 2.0,  # aim 1.5
    "realtime_real_time_factor": 0.99,  # and no late periods (none late)
}
#: the lockstep variants: bringup's recording arguments
VARIANTS = {"in_process": ["--record"], "over_dds": ["--record", "--record-over-dds"], "none": []}
#: payload key of each variant's aggregate ("recording" and "no_recording": bench/summary.py)
VARIANT_KEYS = {"in_process": "recording", "over_dds": "recording_over_dds", "none": "no_recording"}


def first_command_watcher(env: dict, started: float, result: dict):
    """A thread with its own rclpy context that notes when the first command appears."""
    os.environ["ROS_DOMAIN_ID"] = env["ROS_DOMAIN_ID"]
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
    for name in ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE"):
        if env.get(name):
            os.environ[name] = env[name]
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from ddarm_idic.ros import qos as Q

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bench_first_tick", context=context)

    def on_command(_msg):
        if "first_command_at" not in result:
            result["first_command_at"] = time.monotonic()
            result["first_command_s"] = result["first_command_at"] - started

    Q.subscription(node, T.COMMANDS, on_command, T.Qos("reliable", "volatile", 10))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    while "first_command_s" not in result and not result.get("stop"):
        executor.spin_once(timeout_sec=0.05)
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=context)


def run_once(index: int, tmp: Path, variant: str, mode: str = "lockstep") -> dict:
    """One bringup run: ``variant`` one of VARIANTS (how it records), ``mode`` lockstep or
    realtime."""
    env = bench_env(100 + index)
    record = bool(VARIANTS[variant])
    name = f"{mode}_{variant}{index}"
    bag, out = tmp / f"bag_{name}", tmp / f"out_{name}"
    cmd = [str(BIN / "bringup"), "--mode", mode, "--duration", str(DURATION), "--out", str(out)]
    if record:
        cmd += [VARIANTS[variant][0], str(bag), *VARIANTS[variant][1:]]
    watch: dict = {}
    load_before = os.getloadavg()
    started = time.monotonic()
    watcher = threading.Thread(target=first_command_watcher, args=(env, started, watch),
                               daemon=True)
    watcher.start()
    log = tmp / f"bringup_{name}.log"
    code, wall, sampler = run_logged(cmd, env, log, timeout=900)
    watch["stop"] = True
    watcher.join(timeout=5)
    if code != 0:
        raise RuntimeError(f"bringup failed (exit {code}); see {log}:\n{log.read_text()[-3000:]}")
    figures = json.loads((out / "metrics_nodes.json").read_text())
    sim = figures["simulator"]
    processes = {k: v for k, v in sampler.per_process().items() if k in PROCESSES}
    # the window: from the first command (sim time starts) to the simulator's last sample
    sim_end = max((t for e in sampler.stats.values() if e["name"] == "simulator"
                   for t, _ in e["samples"]), default=None)
    window = None
    if "first_command_at" in watch and sim_end is not None:
        window = {k: v for k, v in sampler.cpu_in_window(watch["first_command_at"], sim_end).items()
                  if k in PROCESSES}
    core_s = {k: v / sim["sim_time_s"] for k, v in (window or {}).items()}
    run = {
        "recording": record,
        "variant": variant,
        "mode": mode,
        "wall_time_s": wall,
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "real_time_factor": sim["real_time_factor"],
        "simulator": sim,
        "processes": processes,
        "cpu_s_from_first_tick": window,
        "core_s_per_sim_s": core_s,
        # every process of the run together (the first-tick window)
        "core_s_per_sim_s_all_processes": sum(core_s.values()) if core_s else None,
        "late_periods": sim.get("late_periods"),
        "first_command_s": watch.get("first_command_s"),
        "max_free_motion_error_m": figures.get("max_free_motion_error_m"),
        "peak_contact_force_N": figures.get("peak_contact_force_N"),
        "contact_force_at_path_midpoint_N": figures.get("contact_force_at_path_midpoint_N"),
    }
    if record:
        metadata = yaml.safe_load(
            (bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        run["messages_recorded"] = metadata["message_count"]
        counts = {t["topic_metadata"]["name"]: t["message_count"]
                  for t in metadata["topics_with_message_count"]}
        run["joint_states_recorded"] = counts.get(T.JOINT_STATES.name)
        run["wrenches_recorded"] = counts.get(T.WRENCH.name)
        run["messages_lost"] = (read_recorder_summary(bag) or {}).get("lost")
    return run


def aggregate(runs: list) -> dict:
    """Medians and spread of a list of runs (all with or all without recording)."""
    if not runs:
        return {}
    names = sorted({n for r in runs for n in r["core_s_per_sim_s"]})
    out = {
        "repetitions": len(runs),
        "real_time_factor": summary([r["real_time_factor"] for r in runs]),
        "wall_time_s": summary([r["wall_time_s"] for r in runs]),
        "load_average_1min": summary([r["load_average_before"][0] for r in runs]
                                     + [r["load_average_after"][0] for r in runs]),
        "start_to_first_control_tick_s": summary(
            [r["first_command_s"] for r in runs if r["first_command_s"] is not None]
            or [float("nan")]),
        "core_s_per_sim_s": {
            n: summary([r["core_s_per_sim_s"][n] for r in runs if n in r["core_s_per_sim_s"]])
            for n in names},
        "cpu_s_whole_process": {
            n: summary([r["processes"][n]["cpu_s"] for r in runs if n in r["processes"]])
            for n in names},
        "core_s_per_sim_s_all_processes": summary(
            [r["core_s_per_sim_s_all_processes"] for r in runs
             if r.get("core_s_per_sim_s_all_processes") is not None] or [float("nan")]),
        "peak_memory_mb_per_process": {
            n: summary([r["processes"][n]["peak_memory_mb"] for r in runs if n in r["processes"]])
            for n in names},
        "max_free_motion_error_m": [r["max_free_motion_error_m"] for r in runs],
        "peak_contact_force_N": [r["peak_contact_force_N"] for r in runs],
        "contact_force_at_path_midpoint_N": [r["contact_force_at_path_midpoint_N"] for r in runs],
    }
    if runs[0]["recording"]:
        out["messages_recorded"] = summary([r["messages_recorded"] for r in runs])
        out["joint_states_recorded"] = [r["joint_states_recorded"] for r in runs]
        out["messages_lost"] = [r.get("messages_lost") for r in runs]
    if runs[0].get("mode") == "realtime":
        out["late_periods"] = [r.get("late_periods") for r in runs]
    return out


def ratios(runs: list, numerator: str, denominator: str, key: str = "real_time_factor") -> dict:
    """``key`` of variant ``numerator`` over that of ``denominator``, per repetition (the runs are
    interleaved: a change of the machine's load hits both alike), medians and spread."""
    by_rep: dict = {}
    for r in runs:
        if r["mode"] == "lockstep":
            by_rep.setdefault(r["repetition"], {})[r["variant"]] = r[key]
    values = [v[numerator] / v[denominator] for v in by_rep.values()
              if numerator in v and denominator in v and v[denominator]]
    return summary(values) if values else {}


def print_run(r):
    print(f"  run {r['repetition']} {r['mode']} {r['variant']}: RTF {r['real_time_factor']:.3f}, "
          f"load {r['load_average_before'][0]:.1f}, "
          + ", ".join(f"{k} {v:.3f}" for k, v in sorted(r["core_s_per_sim_s"].items()))
          + " core-s/sim-s"
          + (f", late periods {r['late_periods']}" if r["mode"] == "realtime" else ""), flush=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--variants", nargs="+", choices=tuple(VARIANTS), default=list(VARIANTS),
                        help="lockstep variants, run interleaved (default: all three)")
    parser.add_argument("--realtime", type=int, default=None, metavar="N",
                        help="realtime runs, recorded in-process and unrecorded "
                             "(default: --repetitions)")
    args = parser.parse_args(argv)
    realtime = args.repetitions if args.realtime is None else args.realtime
    runs = []
    with tempfile.TemporaryDirectory(prefix="ddarm_bench_system_") as tmp:
        for i in range(max(args.repetitions, realtime)):  # interleaved: load changes hit all alike
            plan = [(v, "lockstep") for v in args.variants] if i < args.repetitions else []
            if i < realtime:
                plan += [("in_process", "realtime"), ("none", "realtime")]
            for variant, mode in plan:
                runs.append(run_once(i, Path(tmp), variant, mode))
                runs[-1]["repetition"] = i
                print_run(runs[-1])
    lockstep = [r for r in runs if r["mode"] == "lockstep"]
    payload = {
        "sim_duration_s": DURATION,
        **{VARIANT_KEYS[v]: aggregate([r for r in lockstep if r["variant"] == v])
           for v in VARIANTS},
        "realtime_recording": aggregate([r for r in runs if r["mode"] == "realtime"
                                         and r["variant"] == "in_process"]),
        "realtime_no_recording": aggregate([r for r in runs if r["mode"] == "realtime"
                                            and r["variant"] == "none"]),
        "ratios": {
            "real_time_factor_in_process_over_dds": ratios(runs, "in_process", "over_dds"),
            "real_time_factor_in_process_over_none": ratios(runs, "in_process", "none"),
            "all_processes_core_s_in_process_over_dds": ratios(
                runs, "in_process", "over_dds", "core_s_per_sim_s_all_processes"),
        },
        "targets": TARGETS,
        "issue_22_targets": ISSUE_22_TARGETS,
        "runs": runs,
    }
    # the simulator's figures with the controller and the recorder subscribed (bench_simulator_step)
    recorded = [r for r in lockstep if r["recording"]]
    if recorded:
        payload["simulator"] = {
            "steps_per_s": summary([r["simulator"]["steps_per_s"] for r in recorded]),
            "real_time_factor": summary([r["simulator"]["real_time_factor"] for r in recorded]),
        }
    path = write_result("system", payload)
    for key in ("recording", "recording_over_dds", "no_recording", "realtime_recording",
                "realtime_no_recording"):
        agg = payload[key]
        if agg:
            print(f"whole system, {key.replace('_', ' ')}: "
                  f"RTF {agg['real_time_factor']['median']:.2f} "
                  f"(load {agg['load_average_1min']['median']:.1f}), first tick after "
                  f"{agg['start_to_first_control_tick_s']['median']:.2f} s")
    print(f"-> {path}")
    return payload


if __name__ == "__main__":
    main()
