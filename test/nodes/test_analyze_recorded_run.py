"""Record a node run with `bringup --record`, then `analyze` the bag: the whole user path.

The lockstep simulator, trajectory and controller run 3.6 s of sim time (into the wall:
first contact near 3.17 s, the deepest point of the path at 3.5 s); the recorder must
have every 25 kHz step, and the analysis of its bag the paper's figures.
"""

import json
import re
import subprocess

import pytest
from conftest import executable
from ddarm_idic.bag.reading import read_recorder_summary
from rosbags.highlevel import AnyReader

DURATION = 3.6
# bringup's SIGINT stage (3 s by default) as a generous bound: a clean stop is checked, not its
# wall time (a node took about 1 s to exit after SIGINT on the loaded 2-core machine)
SIGINT_STAGE = ("--sigint-timeout", "60")


def test_recorded_run_has_every_step_and_analyses_like_the_paper(ros_env, tmp_path):
    bag = tmp_path / "bag"
    run = subprocess.run([executable("bringup"), "--mode", "lockstep", "--duration", str(DURATION),
                          "--record", str(bag), "--out", str(tmp_path), *SIGINT_STAGE],
                         env=ros_env, capture_output=True, text=True, timeout=900)
    log = run.stdout + run.stderr
    assert run.returncode == 0, log[-4000:]
    analysis = subprocess.run([executable("analyze"), str(bag), "--out", str(tmp_path / "analysis")],
                              capture_output=True, text=True, timeout=600)
    assert analysis.returncode == 0, analysis.stderr[-3000:]
    metrics = json.loads((tmp_path / "analysis" / "metrics.json").read_text())

    # every simulator step is in the bag (re-publications of a tick state counted once)
    steps = int(re.search(r"\[simulator\]: summary steps=(\d+)", log).group(1))
    stamps = set()
    with AnyReader([bag]) as reader:
        assert {c.topic for c in reader.connections} >= {"/joint_states", "/ft_sensor/wrench",
                                                          "/idic/reference", "/clock"}
        conns = [c for c in reader.connections if c.topic == "/joint_states"]
        for conn, _, raw in reader.messages(connections=conns):
            stamp = reader.deserialize(raw, conn.msgtype).header.stamp
            stamps.add(stamp.sec * 10**9 + stamp.nanosec)
    assert len(stamps) == steps + 1 and max(stamps) == steps * 40_000
    # nothing lost in a queue; of the controller's record topics (replayed to a reader that
    # discovery matched late) nothing published before the recorder's first message either (the
    # simulator's re-publications of t = 0 while it waits may come before: every step is checked
    # above; /effort_controller/commands is volatile, /idic/command is its record)
    recorded = read_recorder_summary(bag)["topics"]
    assert metrics["recorder"]["lost"] == 0, recorded
    assert all(t["lost"] == 0 for t in recorded.values()), recorded
    assert all(t["before_first"] == 0 for name, t in recorded.items() if name.startswith("/idic/")), recorded
    assert recorded["/idic/command"]["received"] == recorded["/idic/task_error"]["received"], recorded

    # the paper's figures from the bag
    assert metrics["storage"] == "mcap"
    assert metrics["sim_duration_s"] == pytest.approx(DURATION, abs=1e-6)
    assert metrics["tracking_error_m"]["before_contact"]["max"] < 1e-4
    assert metrics["first_contact_time_s"] == pytest.approx(2.67, abs=0.01)  # after the path start
    assert 40.0 < metrics["contact_force"]["at_deepest_reference_N"] < 65.0
    assert metrics["contact_force"]["peak_normal_N"] > 60.0  # the impact
    # the analysis (from the joint states) and the controller (what it published) agree
    consistency = metrics["controller_consistency"]
    ticks = int(re.search(r"\[idic_controller\] (\d+) ticks from", log).group(1))
    assert ticks == int(DURATION * 250) + 1, log[-4000:]  # the state at t = 0 ... 3.6 s
    assert consistency["ticks_compared"] == ticks
    for key in ("task_error_max_diff_m", "null_velocity_max_diff", "manipulability_max_diff"):
        assert consistency[key] < 1e-9, key
    assert (tmp_path / "analysis" / "fig3.png").is_file()
