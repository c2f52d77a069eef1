"""Ctrl-C in a terminal (SIGINT to bringup's process group) while bringup runs every node and
records: everything stops on the first SIGINT (no escalation), bringup exits 0, no process of the run is left anywhere in
/proc (found by the run's own ROS_DOMAIN_ID in its environment, so grandchildren count too), and
the bag is complete and readable; the recorder process (``--record-over-dds``) or the simulator
recording in its own process (``--record``) alike."""

import os
import signal
import subprocess
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from std_msgs.msg import Float64MultiArray

from conftest import CONFIG, executable, RECORDING_DEFAULTS, wait_until
from rclpy_peer import RosPeer


def processes_of_domain(domain: str) -> dict:
    """pid -> command line of every live process whose environment has ROS_DOMAIN_ID=domain."""
    found = {}
    marker = f"ROS_DOMAIN_ID={domain}".encode()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            if marker not in (entry / "environ").read_bytes().split(b"\0"):
                continue
            state = (entry / "stat").read_text().rsplit(") ", 1)[-1][0]
            if state != "Z":
                found[int(entry.name)] = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except (FileNotFoundError, ProcessLookupError, PermissionError):
            continue
    return found


@pytest.mark.parametrize("record_args, processes", [
    (["--record-over-dds"], ("simulator", "idic_controller", "trajectory", "recorder")),
    ([], ("simulator", "idic_controller", "trajectory")),  # in-process: the simulator records
], ids=["over_dds", "in_process"])
def test_ctrl_c_on_the_process_group_stops_everything(ros_env, tmp_path, record_args, processes):
    bag = tmp_path / "run"
    log_path = tmp_path / "bringup.log"
    with open(log_path, "w") as log:
        proc = subprocess.Popen(
            # a generous SIGINT stage: every node must stop on the Ctrl-C (no escalation), however slowly
            [executable("bringup"), "--params-file", str(CONFIG), "--record", str(bag), *record_args,
             "--sigint-timeout", "60"],
            env=ros_env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
        )
    text = lambda: log_path.read_text(errors="replace")  # noqa: E731
    domain = ros_env["ROS_DOMAIN_ID"]
    try:
        assert wait_until(
            lambda: "[trajectory]: published" in text() and "IDIC controller ready" in text()
            and RECORDING_DEFAULTS in text(), timeout=60.0,
        ), text()
        with RosPeer(ros_env) as peer:  # mid-run: the controller is commanding
            commands = []
            peer.node.create_subscription(
                Float64MultiArray, "/effort_controller/commands", commands.append, 100)
            # the recorder subscribes a topic once the graph shows its publisher: wait until its
            # subscription is there (simulator, recorder and this peer), then for commands after it
            topic = "/effort_controller/commands"
            assert wait_until(lambda: peer.node.count_subscribers(topic) >= 3, timeout=60.0), text()
            matched_at = len(commands)
            assert wait_until(lambda: len(commands) > matched_at + 50, timeout=60.0), text()
        running = processes_of_domain(domain)
        names = " ".join(running.values())
        assert all(n in names for n in processes), running
        os.killpg(proc.pid, signal.SIGINT)  # what the terminal does on Ctrl-C
        # a failure bound only (the recorder's final drain alone may take 5 s by design)
        code = proc.wait(timeout=400.0)
        left = wait_until(lambda: not processes_of_domain(domain), timeout=10.0) or processes_of_domain(domain)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        for pid in processes_of_domain(domain):
            os.kill(pid, signal.SIGKILL)
    assert code == 0, text()
    # stopped on the first SIGINT: bringup logs every escalation
    assert "SIGTERM to" not in text() and "SIGKILL to" not in text(), text()
    assert left is True, f"left over: {left}"
    with AnyReader([bag]) as reader:
        topics = {c.topic for c in reader.connections}
        assert {"/joint_states", "/effort_controller/commands", "/idic/reference"} <= topics
        assert reader.message_count > 1000
