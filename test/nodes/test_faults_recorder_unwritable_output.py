"""An output folder the recorder cannot write (even as root: /proc, /sys), or a full file
system, is one clear error line at start and exit code != 0; a disk that fills up mid-run stops
the recording with an error (exit != 0) and closes a readable bag with what was written (MCAP and
sqlite3: the recorder keeps 2 MiB reserved for the close).

The tests run as root here, so chmod would not stop writes: they use pseudo file systems and
small tmpfs mounts; where mounting is not permitted (a non-root CI user) they are skipped and the
run ends with a section that names them (conftest.pytest_terminal_summary)."""

import signal
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from conftest import RECORDING_DEFAULTS, wait_until


def run_recorder(nodes, output):
    proc = nodes.start("recorder", "-p", f"output:={output}", "-p", "use_sim_time:=false")
    proc.wait(timeout=60)
    return proc.returncode, nodes.log_text(proc)


def one_error_line(log):
    errors = [line for line in log.splitlines() if line.startswith("recorder:")]
    assert len(errors) == 1, log
    assert "Traceback" not in log
    return errors[0]


@pytest.mark.parametrize("output", ["/proc/ddarm_bag", "/sys/ddarm_bag"])
def test_pseudo_file_system_is_refused(nodes, output):
    code, log = run_recorder(nodes, output)
    assert code != 0
    line = one_error_line(log)
    assert output in line or str(Path(output).parent) in line
    assert "recording" not in log  # never claimed to record


@pytest.fixture
def small_tmpfs(tmp_path):
    """A factory of size-limited tmpfs mounts under tmp_path, unmounted afterwards."""
    mounts = []

    def mount(size):
        point = tmp_path / f"fs{len(mounts)}"
        point.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(point)],
                              capture_output=True, text=True)
        if done.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
        mounts.append(point)
        return point

    yield mount
    for point in mounts:
        subprocess.run(["umount", "-l", str(point)], capture_output=True)


def test_full_file_system_is_refused_at_start(nodes, small_tmpfs):
    fs = small_tmpfs("8m")
    with open(fs / "fill", "wb") as f:  # leave less than the recorder's minimum free
        f.write(b"\0" * (6 * 1024 * 1024))
    code, log = run_recorder(nodes, fs / "bag")
    assert code != 0
    line = one_error_line(log)
    assert "bytes free" in line, line
    assert not (fs / "bag").exists()


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_disk_full_mid_run_is_an_error_not_a_silent_loss(nodes, ros_env, small_tmpfs, storage):
    fs = small_tmpfs("6m")  # passes the start check, fills within seconds at 25 kHz
    rec = nodes.start("recorder", "-p", f"output:={fs / 'bag'}", "-p", "use_sim_time:=false",
                      "-p", f"storage:={storage}")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30), nodes.log_text(rec)
    publisher = subprocess.Popen(
        [sys.executable, "-m", "ddarm_idic.nodes.load_publisher", "--steps", "0"],
        env=ros_env, stdout=subprocess.DEVNULL, start_new_session=True)
    try:
        # the recorder stops by itself when the disk is full
        assert wait_until(lambda: rec.poll() is not None, 90), nodes.log_text(rec)
    finally:
        publisher.send_signal(signal.SIGINT)
        publisher.wait(timeout=30)
    log = nodes.log_text(rec)
    assert rec.returncode != 0, log
    assert "recording stopped" in log and ("disk is full" in log or "No space left" in log), log
    assert "Traceback" not in log
    # the bag was closed in the room the recorder reserved at start: metadata.yaml, the MCAP
    # summary / the sqlite3 commit and the message definitions are there, the reserve is gone
    assert sorted(p.name for p in (fs / "bag").iterdir()) == sorted(
        ["metadata.yaml", "bag.mcap" if storage == "mcap" else "bag.db3"])
    with AnyReader([fs / "bag"]) as reader:
        states = [c for c in reader.connections if c.topic == "/joint_states"]
        assert reader.message_count > 1000
        count = 0
        for conn, _, raw in reader.messages(connections=states):
            assert reader.deserialize(raw, conn.msgtype).name == ["joint1", "joint2", "joint3"]
            count += 1
        assert count > 500
