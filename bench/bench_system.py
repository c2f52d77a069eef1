"""Benchmark 3: the whole system, ``bringup`` in lockstep with the recorder, the 6 s paper scenario.

Reports wall time, real-time factor (sim time / wall time while the simulator runs), CPU seconds
and peak memory (VmHWM) per process, messages recorded, and the time from start to the first
control tick (first /effort_controller/commands message seen by this process).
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

DURATION = 6.6  # s of sim time: 0.5 s start delay + 6 s path + margin


def first_command_watcher(env: dict, started: float, result: dict):
    """A thread with its own rclpy context that notes when the first command appears."""
    os.environ["ROS_DOMAIN_ID"] = env["ROS_DOMAIN_ID"]
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Float64MultiArray

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bench_first_tick", context=context)

    def on_command(_msg):
        result.setdefault("first_command_s", time.monotonic() - started)

    node.create_subscription(Float64MultiArray, "/effort_controller/commands", on_command, 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    while "first_command_s" not in result and not result.get("stop"):
        executor.spin_once(timeout_sec=0.05)
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=context)


def run_once(index: int, tmp: Path) -> dict:
    env = bench_env(100 + index)
    bag, out = tmp / f"bag{index}", tmp / f"out{index}"
    cmd = [str(BIN / "bringup"), "--mode", "lockstep", "--duration", str(DURATION),
           "--record", str(bag), "--out", str(out)]
    watch: dict = {}
    started = time.monotonic()
    watcher = threading.Thread(target=first_command_watcher, args=(env, started, watch), daemon=True)
    watcher.start()
    code, wall, sampler = run_logged(cmd, env, tmp / f"bringup{index}.log", timeout=600)
    watch["stop"] = True
    watcher.join(timeout=5)
    if code != 0:
        raise RuntimeError(f"bringup failed (exit {code}); see {tmp / f'bringup{index}.log'}")
    figures = json.loads((out / "metrics_nodes.json").read_text())
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    processes = {k: v for k, v in sampler.per_process().items()
                 if k in ("simulator", "idic_controller", "trajectory", "recorder", "bringup")}
    return {
        "wall_time_s": wall,
        "simulator": figures["simulator"],
        "processes": processes,
        "messages_recorded": metadata["message_count"],
        "first_command_s": watch.get("first_command_s"),
        "max_free_motion_error_m": figures.get("max_free_motion_error_m"),
        "peak_contact_force_N": figures.get("peak_contact_force_N"),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="ddarm_bench_system_") as tmp:
        runs = [run_once(i, Path(tmp)) for i in range(args.repetitions)]
    names = sorted({name for run in runs for name in run["processes"]})
    payload = {
        "sim_duration_s": DURATION,
        "wall_time_s": summary([r["wall_time_s"] for r in runs]),
        "real_time_factor": summary([r["simulator"]["real_time_factor"] for r in runs]),
        "start_to_first_control_tick_s": summary(
            [r["first_command_s"] for r in runs if r["first_command_s"] is not None] or [float("nan")]
        ),
        "messages_recorded": summary([r["messages_recorded"] for r in runs]),
        "cpu_s_per_process": {
            n: summary([r["processes"][n]["cpu_s"] for r in runs if n in r["processes"]]) for n in names
        },
        "peak_memory_mb_per_process": {
            n: summary([r["processes"][n]["peak_memory_mb"] for r in runs if n in r["processes"]])
            for n in names
        },
        "simulator": {
            "steps_per_s": summary([r["simulator"]["steps_per_s"] for r in runs]),
            "real_time_factor": summary([r["simulator"]["real_time_factor"] for r in runs]),
        },
        "max_free_motion_error_m": max(r["max_free_motion_error_m"] or 0.0 for r in runs),
        "targets": {"real_time_factor": 0.5, "start_to_first_control_tick_s": 3.0,
                    "peak_memory_mb_per_process": 300},
        "runs": runs,
    }
    path = write_result("system", payload)
    print(
        f"whole system: RTF {payload['real_time_factor']['median']:.2f}, wall "
        f"{payload['wall_time_s']['median']:.1f} s, first tick after "
        f"{payload['start_to_first_control_tick_s']['median']:.2f} s, "
        f"{payload['messages_recorded']['median']:.0f} messages recorded -> {path}"
    )
    return payload


if __name__ == "__main__":
    main()
