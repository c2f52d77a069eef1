"""Benchmark 2: the simulator's 25 kHz step (integration + /joint_states + /ft_sensor/wrench).

The lockstep simulator alone, told to go on with zero torque when no command comes
(on_lockstep_timeout: zero_torque, lockstep_timeout: 0), for ``--sim-seconds``, in three
variants run interleaved (``--variants``):

* ``alone``: no subscriber;
* ``in_process``: recording its own bag (``record``: every message handed to the bag writer in
  the simulator's process, issue 22);
* ``over_dds``: the recorder process subscribed (reliable, every message over DDS), the
  simulator gated on it (``wait_for_subscribers``) as ``bringup --record-over-dds`` does.

With the controller and the recorder: the simulator's own figures from the whole system
benchmark (bench_system). Steps per second are the simulator's ``summary`` line (steps / wall
time while running); the ratios are per repetition (interleaved: a load change hits all alike).
"""

from __future__ import annotations

import argparse
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from bench.common import summary, write_result
from bench.procs import BIN, bench_env, parse_summary, run_logged
from ddarm_idic.contract.topics import STATE_TOPICS
from ddarm_idic.core.model import default_config_path

VARIANTS = ("alone", "in_process", "over_dds")
RECORDER_READY = "recording "  # the recorder's start line


def run_once(variant: str, sim_seconds: float, log_dir: Path, index: int) -> dict:
    env = bench_env(index)
    bag = log_dir / f"bag_{variant}_{index}"
    cmd = [
        str(BIN / "simulator"), "--ros-args", "--params-file", str(default_config_path()),
        "-p", "on_lockstep_timeout:=zero_torque", "-p", "lockstep_timeout:=0.0",
        "-p", f"duration:={sim_seconds:.3f}",
    ]
    recorder = None
    if variant == "in_process":
        cmd += ["-p", f"record:={bag}"]
    elif variant == "over_dds":
        cmd += ["-p", f"wait_for_subscribers:=[{','.join(t.name for t in STATE_TOPICS)}]"]
        recorder_log = open(log_dir / f"recorder_{index}.log", "w")
        recorder = subprocess.Popen(
            [str(BIN / "recorder"), "--ros-args", "--params-file", str(default_config_path()),
             "-p", f"output:={bag}"], env=env, stdout=recorder_log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 60
        while RECORDER_READY not in Path(recorder_log.name).read_text():
            if time.monotonic() > deadline or recorder.poll() is not None:
                raise RuntimeError(f"recorder did not start; see {recorder_log.name}")
            time.sleep(0.05)
    log = log_dir / f"simulator_{variant}_{index}.log"
    try:
        code, wall, _ = run_logged(cmd, env, log, timeout=120 + 20 * sim_seconds)
    finally:
        if recorder is not None:
            recorder.send_signal(signal.SIGINT)
            recorder.wait(timeout=60)
    figures = parse_summary(log.read_text())
    if code != 0 or "steps_per_s" not in figures:
        raise RuntimeError(f"simulator run failed (exit {code}); see {log}")
    return figures


def main(argv=None, system_result=None):
    """``system_result``: the payload of bench_system, whose simulator figures are added."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--sim-seconds", type=float, default=2.0)
    parser.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS))
    args = parser.parse_args(argv)
    runs = {v: [] for v in args.variants}
    with tempfile.TemporaryDirectory(prefix="ddarm_bench_sim_") as tmp:
        for i in range(args.repetitions):
            for variant in args.variants:
                runs[variant].append(run_once(variant, args.sim_seconds, Path(tmp), i))
                print(f"  run {i} {variant}: {runs[variant][-1]['steps_per_s']:.0f} steps/s",
                      flush=True)
    key = {"alone": "no_subscriber", "in_process": "recording_in_process",
           "over_dds": "recorder_subscribed"}
    payload = {key[v]: {"sim_seconds": args.sim_seconds,
                        "steps_per_s": summary([r["steps_per_s"] for r in rs]),
                        "real_time_factor": summary([r["real_time_factor"] for r in rs])}
               for v, rs in runs.items()}
    payload["ratios"] = {
        f"steps_per_s_{v}_over_alone": summary([a["steps_per_s"] / b["steps_per_s"]
                                                for a, b in zip(runs[v], runs["alone"])])
        for v in runs if v != "alone" and "alone" in runs}
    payload["targets"] = {"no_subscriber_steps_per_s": 30000}
    if system_result:
        payload["with_controller_and_recorder"] = system_result["simulator"]
    path = write_result("simulator_step", payload)
    for v in runs:
        print(f"simulator, {v}: {payload[key[v]]['steps_per_s']['median']:.0f} steps/s "
              f"(median of {args.repetitions})")
    for name, stat in payload["ratios"].items():
        print(f"  {name}: {stat['median']:.3f} ({stat['min']:.3f}-{stat['max']:.3f})")
    print(f"-> {path}")
    return payload


if __name__ == "__main__":
    main()
