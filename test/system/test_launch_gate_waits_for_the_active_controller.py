"""launch_gate active (the launch file's realtime gate) waits until the managed controller's
lifecycle state is active: not while it is unconfigured or inactive (configured, not
commanding), and exits 0 once it has been activated."""

import subprocess
import sys
import time

from conftest import wait_until
from lifecycle_client import change_state
from rclpy_peer import RosPeer


def test_gate_opens_when_the_controller_is_active(nodes, ros_env, tmp_path):
    ctl = nodes.start("idic_controller", "-p", "autostart:=false")
    log_path = tmp_path / "gate.log"
    with open(log_path, "w") as log:
        gate = subprocess.Popen([sys.executable, "-m", "ddarm_idic.cli.launch_gate", "active",
                                 "--node", "/idic_controller", "--timeout", "300"],
                                env=ros_env, stdout=log, stderr=subprocess.STDOUT)
    text = log_path.read_text
    try:
        assert wait_until(lambda: "waiting for active (/idic_controller" in text(), 60.0), text()
        with RosPeer(ros_env) as peer:
            assert change_state(peer, "idic_controller", "configure"), nodes.log_text(ctl)
            time.sleep(1.0)  # the window of a negative check: inactive is not active
            assert gate.poll() is None, text()
            assert change_state(peer, "idic_controller", "activate"), nodes.log_text(ctl)
            assert gate.wait(timeout=60.0) == 0, text()
        assert "active seen on /idic_controller" in text()
    finally:
        gate.kill()
        gate.wait()
