"""The simulator's in-process recording refuses a bag path the recorder refuses (a missing
folder, an existing path: a bag is never overwritten) and topics that are not absolute names:
one clear line on stderr, exit code 2, no traceback, nothing written."""

import subprocess

import pytest
from conftest import CONFIG, executable


def run(ros_env, *args):
    return subprocess.run(
        [executable("simulator"), "--ros-args", "--params-file", str(CONFIG), *args],
        env=ros_env, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("case", ["missing folder", "existing path", "relative topic"])
def test_refused_recording_is_one_clear_line(case, ros_env, tmp_path):
    existing = tmp_path / "old_bag"
    existing.mkdir()
    (existing / "keep").write_text("mine")
    args, expected = {
        "missing folder": (["-p", f"record:={tmp_path / 'no' / 'bag'}"], "does not exist"),
        "existing path": (["-p", f"record:={existing}"], "never overwrites"),
        "relative topic": (["-p", f"record:={tmp_path / 'bag'}", "-p", "record_topics:=[clock]"],
                           "record_topics"),
    }[case]
    proc = run(ros_env, *args)
    assert proc.returncode == 2, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("simulator: error:")]
    assert len(errors) == 1 and expected in errors[0], proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old_bag"]
    assert (existing / "keep").read_text() == "mine"
