"""launch_gate (the launch file's wait before the gated node) exits 0 once what bringup waits for
is on the graph, goes on after its timeout like bringup, and exits 130 when interrupted (the
launch is shutting down, so the gated node must not start)."""

import signal
import subprocess
import sys

from conftest import wait_until
from rclpy_peer import RosPeer
from std_msgs.msg import Float64MultiArray


def gate(ros_env, tmp_path, *args):
    log = open(tmp_path / "gate.log", "w")
    proc = subprocess.Popen([sys.executable, "-m", "ddarm_idic.cli.launch_gate", *args],
                            env=ros_env, stdout=log, stderr=subprocess.STDOUT)
    proc.log_path = tmp_path / "gate.log"
    return proc


def text(proc):
    return proc.log_path.read_text()


def test_reference_gate_opens_on_the_latched_path(nodes, ros_env, tmp_path):
    proc = gate(ros_env, tmp_path, "reference", "--timeout", "120")
    try:
        assert wait_until(lambda: "waiting for reference" in text(proc), timeout=60.0), text(proc)
        assert proc.poll() is None  # nothing published yet
        nodes.start("trajectory", "-p", "use_sim_time:=false")  # publishes at once
        assert proc.wait(timeout=60.0) == 0, text(proc)
        assert "reference seen on /idic/reference" in text(proc)
    finally:
        proc.kill()


def test_controller_gate_opens_on_a_command_publisher_on_the_remapped_topic(ros_env, tmp_path):
    proc = gate(ros_env, tmp_path, "controller", "--topic", "/arm/commands", "--timeout", "120")
    try:
        assert wait_until(lambda: "waiting for controller" in text(proc), timeout=60.0), text(proc)
        with RosPeer(ros_env) as peer:
            # only the remapped topic has a publisher: a gate on the contract's topic would time out
            peer.node.create_publisher(Float64MultiArray, "/arm/commands", 10)
            assert proc.wait(timeout=60.0) == 0, text(proc)
        assert "controller seen on /arm/commands" in text(proc)
    finally:
        proc.kill()


def test_gate_goes_on_after_its_timeout(ros_env, tmp_path):
    proc = gate(ros_env, tmp_path, "reference", "--timeout", "0.5")
    assert proc.wait(timeout=120.0) == 0, text(proc)
    assert "going on anyway" in text(proc)


def test_interrupted_gate_exits_130(ros_env, tmp_path):
    proc = gate(ros_env, tmp_path, "reference", "--timeout", "600")
    try:
        assert wait_until(lambda: "waiting for reference" in text(proc), timeout=60.0), text(proc)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30.0) == 130, text(proc)
    finally:
        proc.kill()
