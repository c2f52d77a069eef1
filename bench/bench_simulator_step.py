"""Benchmark 2: the simulator's 25 kHz step (integration + /joint_states + /ft_sensor/wrench).

* no subscriber: the lockstep simulator alone, told to go on with zero torque when no command
  comes (on_lockstep_timeout: zero_torque, lockstep_timeout: 0), for ``--sim-seconds``;
* with the controller and the recorder subscribed: the simulator's own figures from the whole
  system benchmark (bench_system), which runs bringup with recording.
Steps per second are the simulator's ``summary`` line (steps / wall time while running).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from bench.common import summary, write_result
from bench.procs import BIN, bench_env, parse_summary, run_logged
from ddarm_idic.core.model import default_config_path


def run_alone(sim_seconds: float, log_dir: Path, index: int) -> dict:
    cmd = [
        str(BIN / "simulator"), "--ros-args", "--params-file", str(default_config_path()),
        "-p", "on_lockstep_timeout:=zero_torque", "-p", "lockstep_timeout:=0.0",
        "-p", f"duration:={sim_seconds:.3f}",
    ]
    log = log_dir / f"simulator_alone_{index}.log"
    code, wall, _ = run_logged(cmd, bench_env(index), log, timeout=120 + 20 * sim_seconds)
    figures = parse_summary(log.read_text())
    if code != 0 or "steps_per_s" not in figures:
        raise RuntimeError(f"simulator run failed (exit {code}); see {log}")
    return figures


def main(argv=None, system_result=None):
    """``system_result``: the payload of bench_system, whose simulator figures are added."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--sim-seconds", type=float, default=2.0)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="ddarm_bench_sim_") as tmp:
        runs = [run_alone(args.sim_seconds, Path(tmp), i) for i in range(args.repetitions)]
    payload = {
        "no_subscriber": {
            "sim_seconds": args.sim_seconds,
            "steps_per_s": summary([r["steps_per_s"] for r in runs]),
            "real_time_factor": summary([r["real_time_factor"] for r in runs]),
        },
        "targets": {"no_subscriber_steps_per_s": 30000},
    }
    if system_result:
        payload["with_controller_and_recorder"] = system_result["simulator"]
    path = write_result("simulator_step", payload)
    print(
        "simulator, no subscriber: "
        f"{payload['no_subscriber']['steps_per_s']['median']:.0f} steps/s "
        f"(median of {args.repetitions}) -> {path}"
    )
    return payload


if __name__ == "__main__":
    main()
