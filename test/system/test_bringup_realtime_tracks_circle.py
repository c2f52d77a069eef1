"""The real-arm mode against the real-time simulator tracks the circle, through `bringup`.

`bringup --mode realtime`: simulator `mode: realtime` (paced to the wall clock, newest command
every 1 ms of sim time, on sim time), controller `mode: realtime` (a tick on the first state of
each 4 ms period of state time, the state predicted `command_delay` ahead: on sim time the
latency is not measured).  The run covers the first 2.5 s of the 6 s path, the free-motion part
before the wall (contact comes ~2.67 s into the path).

Bound: measured through bringup on this loaded 2-core machine (load 7-8; simulator real-time
factor 0.3-0.5 because a 25 kHz step with its two publications costs more than 40 us):
0.013-0.12 mm over the free-motion part in most runs, 0.85 mm in one of eight, when the
controller, starved of CPU while it takes every 25 kHz state, skipped periods the real-time
simulator did not wait for (lockstep: 0.013 mm; the timer mode this replaced: 0.44-1.40 mm).
The bound, 1.5 mm, catches a loop made unstable by latency or an uncontrolled start (they grow
to centimetres); the real-arm figures against a 1 kHz driver are bench/bench_real_arm.py's.
It and the share of periods ticked are wall-clock figures (a starved controller skips periods the
real-time simulator does not wait for): `make test-realtime`. `make test` checks the run itself.
"""

import json
import math
import re
import subprocess

import pytest

from conftest import CONFIG, executable

PATH_RUN = 2.5  # s of the path to run (before the first contact)
PERIOD = 0.004  # s, control_rate 250 Hz


def realtime_run(ros_env, tmp_path):
    out = tmp_path / "out"
    duration = 0.5 + PATH_RUN  # start_delay of config/ddarm_idic.yaml + the part of the path
    proc = subprocess.run(
        [executable("bringup"), "--params-file", str(CONFIG), "--mode", "realtime",
         "--duration", str(duration), "--out", str(out),
         "--sigint-timeout", "60"],  # a clean stop is checked, not how fast it is under load
        env=ros_env, capture_output=True, text=True, timeout=300,
    )
    text = proc.stdout + proc.stderr
    info = text[-4000:]
    assert proc.returncode == 0, info
    m = json.loads((out / "metrics_nodes.json").read_text())
    print("\n".join(line for line in proc.stdout.splitlines() if line.startswith("  ")))
    return m, text, info


def test_realtime_bringup_runs_the_path_and_stays_finite(ros_env, tmp_path):
    m, text, info = realtime_run(ros_env, tmp_path)
    sim = m["simulator"]
    # the run covered PATH_RUN s of the path: bringup moved the simulator's end by the
    # path's late start (the trajectory node stamps it from the first /clock it receives)
    path_start = m["path_midpoint_time_s"] - 3.0
    assert sim["sim_time_s"] >= path_start + PATH_RUN - 1e-6, info
    assert sim["steps"] == round(sim["sim_time_s"] * 25000), info
    # the controller ticked from (about) the path start on: bringup's simulator starts its clock
    # once discovery has matched the controller and the trajectory node (wait_for_peers; without
    # it the first tick came 1.8 s into the run once on a loaded machine); a path already under
    # way is joined from the arm, never jumped to (the late-reference rule)
    assert m["first_task_error_time_s"] <= path_start + 1.0, info
    if m["first_task_error_time_s"] > path_start + PERIOD:
        join = re.search(r"joined from the arm over [0-9.]+ s \(peak ([0-9.]+) m/s", text)
        assert join and float(join.group(1)) <= 0.6, info
    assert m["task_error_messages"] > 0 and sim["commands"] > 0 and sim["rejected_commands"] == 0, info
    # free motion only, nothing non-finite
    assert m["first_contact_time_s"] is None and sim["peak_contact_force_N"] == 0.0, info
    error = m["max_free_motion_error_m"]
    assert error is not None and math.isfinite(error), info
    assert m["free_motion_ticks"] == m["task_error_messages"], info
    # (no check on the stale warning: the controller logs it once the simulator has exited)
    assert "non-finite" not in text, info


@pytest.mark.realtime
def test_realtime_mode_against_realtime_simulator_tracks_circle(ros_env, tmp_path):
    m, text, info = realtime_run(ros_env, tmp_path)
    sim = m["simulator"]
    expected_ticks = (sim["sim_time_s"] - m["first_task_error_time_s"]) / PERIOD
    # (not all: a tick is computed on a state the controller received; one that lags behind a
    # real-time driver skips the periods whose states it never saw, the driver keeps the command)
    assert m["task_error_messages"] >= 0.6 * expected_ticks, (expected_ticks, info)
    assert sim["commands"] >= 0.6 * expected_ticks and sim["rejected_commands"] == 0, info
    error = m["max_free_motion_error_m"]
    assert error is not None and error < 1.5e-3, info
