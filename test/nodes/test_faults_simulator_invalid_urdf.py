"""An invalid URDF (not XML, empty, a directory, no movable joints) stops the simulator at start:
one `simulator: error:` line, exit code != 0, no traceback. (A missing file: see
test_simulator_startup_errors.py; the controller: test_controller_bad_urdf_exits.py.)"""

import subprocess

import pytest
from conftest import CONFIG, executable

URDFS = {
    "not xml": "<robot name='x'><link name='a'></robot",
    "empty file": "",
    "no joints": "<robot name='x'><link name='base_link'/></robot>",
    "directory": None,
}


@pytest.mark.parametrize("kind", list(URDFS))
def test_invalid_urdf_is_one_clear_line(kind, ros_env, tmp_path):
    path = tmp_path / "arm.urdf"
    if URDFS[kind] is None:
        path.mkdir()
    else:
        path.write_text(URDFS[kind])
    proc = subprocess.run(
        [executable("simulator"), "--ros-args", "--params-file", str(CONFIG), "-p", f"urdf_path:={path}"],
        env=ros_env, capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode != 0
    errors = [line for line in proc.stderr.splitlines() if line.startswith("simulator: error:")]
    assert len(errors) == 1, proc.stderr
    assert "urdf" in errors[0].lower() or str(path) in errors[0], errors[0]
    assert "Traceback" not in proc.stderr + proc.stdout
