"""With use_sim_time (the config default) bag timestamps are receive times on the /clock time line."""

import json
import subprocess
import sys

from rosbags.highlevel import AnyReader

from conftest import RECORDING_DEFAULTS, wait_until


def test_bag_timestamps_follow_the_sim_clock(nodes, ros_env, tmp_path):
    bag = tmp_path / "sim"
    rec = nodes.start("recorder", "-p", f"output:={bag}")  # config/ddarm_idic.yaml: use_sim_time true
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30)
    run = subprocess.run([sys.executable, "-m", "ddarm_idic.nodes.load_publisher",
                          "--steps", "20000", "--clock"],
                         env=ros_env, capture_output=True, text=True, timeout=180)
    published = json.loads(run.stdout.strip().splitlines()[-1])
    assert published["acked"]
    assert nodes.stop(rec, timeout=60) == 0

    last_clock = (published["steps"] - 1) // 100 * 100 * 40_000  # the last /clock value (ns)
    header_stamps, bag_times = {}, {}
    with AnyReader([bag]) as reader:
        for conn, stamp, raw in reader.messages():
            bag_times.setdefault(conn.topic, []).append(stamp)
            msg = reader.deserialize(raw, conn.msgtype)
            if hasattr(msg, "header"):
                header_stamps.setdefault(conn.topic, []).append(
                    msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
    every = [t for times in bag_times.values() for t in times]
    assert 0 <= min(every) and max(every) <= last_clock  # sim time, not the epoch (~1.7e18 ns)
    assert max(every) >= last_clock // 2  # and it advanced with /clock
    for topic in ("/joint_states", "/ft_sensor/wrench"):
        # taken in order, stamped with a clock that never goes back: bag order = publish order
        stamps = header_stamps[topic]
        assert stamps == sorted(stamps) and len(stamps) == 20000
    assert len(bag_times["/clock"]) == published["counts"]["/clock"]
