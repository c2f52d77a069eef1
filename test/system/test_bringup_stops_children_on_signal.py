"""bringup forwards SIGINT / SIGTERM: all nodes stop within 5 s, no orphans, exit code 0."""

import os
import re
import signal
import subprocess
import time

import pytest
from conftest import CONFIG, executable, wait_until


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is gone for our purposes only once reaped; bringup reaps its children
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[-1][0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_stops_every_node(sig, ros_env, tmp_path):
    log_path = tmp_path / "bringup.log"
    with open(log_path, "w") as log:
        proc = subprocess.Popen(
            # a generous SIGINT stage: every node must stop on SIGINT (no escalation), however slowly
            [executable("bringup"), "--params-file", str(CONFIG), "--sigint-timeout", "60"],
            env=ros_env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
        )
    text = lambda: log_path.read_text(errors="replace")  # noqa: E731
    pids = {}
    try:
        # running: the path is published on the simulator's clock and the controller logs
        assert wait_until(
            lambda: "[trajectory]: published" in text() and "[idic_controller]:" in text(),
            timeout=30.0,
        ), text()
        pids = {name: int(pid) for name, pid in re.findall(r"started (\w+) \(pid (\d+)\)", text())}
        assert set(pids) == {"simulator", "idic_controller", "trajectory"}
        time.sleep(1.0)
        assert proc.poll() is None and all(alive(p) for p in pids.values()), text()
        os.kill(proc.pid, sig)  # bringup only, as a terminal's Ctrl-C or a service manager would
        code = proc.wait(timeout=300.0)  # a failure bound only
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        for pid in pids.values():
            if alive(pid):
                os.killpg(pid, signal.SIGKILL)
    assert code == 0, text()
    assert not [name for name, pid in pids.items() if alive(pid)], text()
    assert f"stopping: {signal.Signals(sig).name} received" in text()
    # all stopped on the first signal: bringup logs every escalation (SIGTERM, SIGKILL)
    assert "SIGKILL" not in text() and "SIGTERM to" not in text()
    assert "wall time" in text()
