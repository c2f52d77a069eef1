"""Bad start-up input: one clear line on stderr, exit code != 0, no traceback."""

import subprocess

import pytest
from conftest import CONFIG, executable

CASES = {
    "missing URDF": (["-p", "urdf_path:=/nonexistent/arm.urdf"], "does not exist"),
    "unknown ee frame": (["-p", "ee_frame:=tool0"], "'tool0' is not in"),
    "non-integer substeps": (["-p", "control_rate:=300.0"], "must be a positive integer"),
    "unknown mode": (["-p", "mode:=fast"], "mode: must be one of"),
    "integer for a double": (["-p", "duration:=6"], "must be a double"),
    "unknown joint": (["-p", "joints:=[joint1, joint2, elbow]"], "not in the URDF"),
    "unreachable start": (["-p", "initial_ee_position:=[2.0, 0.0]"], "initial_ee_position"),
    "negative stiffness": (["-p", "wall_stiffness:=-1.0"], "wall_stiffness"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_start_input_is_one_clear_line(case, ros_env):
    args, expected = CASES[case]
    proc = subprocess.run(
        [executable("simulator"), "--ros-args", "--params-file", str(CONFIG), *args],
        env=ros_env, capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode != 0
    errors = [line for line in proc.stderr.splitlines() if line.startswith("simulator: error:")]
    assert len(errors) == 1, proc.stderr
    assert expected in errors[0]
    assert "Traceback" not in proc.stderr + proc.stdout
