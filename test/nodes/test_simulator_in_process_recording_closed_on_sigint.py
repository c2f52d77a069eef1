"""A simulator recording its own bag (``record``) and stopped with SIGINT mid-run closes the
bag and exits 0: the bag opens, its /joint_states and /ft_sensor/wrench hold every step from
t = 0 to the last one published, each once, in order, log time = stamp."""

import re
import signal
import struct

from conftest import wait_until
from rosbags.highlevel import AnyReader

STEP_NS = 40_000


def test_sigint_closes_the_bag_with_every_step(nodes, tmp_path):
    bag = tmp_path / "bag"
    # free-running: no controller, zero torque at every tick at once
    sim = nodes.start("simulator", "-p", f"record:={bag}", "-p", "on_lockstep_timeout:=zero_torque",
                      "-p", "lockstep_timeout:=0.0")
    mcap = bag / "bag.mcap"
    # chunks of 1 MiB are in the file: the loop has run for thousands of steps
    assert wait_until(lambda: mcap.is_file() and mcap.stat().st_size > 3 * 2**20, 120), \
        nodes.log_text(sim)
    assert nodes.stop(sim, signal.SIGINT, timeout=60) == 0, nodes.log_text(sim)
    log = nodes.log_text(sim)
    assert "Traceback" not in log and "Failed to publish" not in log, log
    steps = int(re.search(r"summary steps=(\d+)", log).group(1))
    assert (bag / "metadata.yaml").is_file() and "[recorder]: recorded" in log
    with AnyReader([bag]) as reader:
        for topic in ("/joint_states", "/ft_sensor/wrench"):
            conns = [c for c in reader.connections if c.topic == topic]
            stamps, log_times = [], []
            for _, log_time, raw in reader.messages(connections=conns):
                sec, nanosec = struct.unpack_from("<iI", raw, 4)
                stamps.append(sec * 10**9 + nanosec)
                log_times.append(log_time)
            # the interrupt may come between a step and its messages
            assert len(stamps) in (steps, steps + 1), (topic, len(stamps), steps)
            assert stamps == [k * STEP_NS for k in range(len(stamps))], topic
            assert log_times == stamps, topic
