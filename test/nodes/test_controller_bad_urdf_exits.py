"""A missing or invalid URDF stops the controller at start with a one-line error, exit code != 0."""

import pytest

from conftest import wait_until


@pytest.mark.parametrize("kind", ["missing", "garbage", "bad_ee_frame"])
def test_bad_model_is_a_clear_error(nodes, tmp_path, kind):
    args = []
    if kind == "missing":
        args = ["-p", f"urdf_path:={tmp_path / 'no_such_arm.urdf'}"]
        expect = "does not exist"
    elif kind == "garbage":
        bad = tmp_path / "broken.urdf"
        bad.write_text("<robot name='x'><link name='a'></robot")
        args = ["-p", f"urdf_path:={bad}"]
        expect = "could not be parsed"
    else:
        args = ["-p", "ee_frame:=gripper_tip"]
        expect = "gripper_tip"
    proc = nodes.start("idic_controller", *args)
    assert wait_until(lambda: proc.poll() is not None, 30.0), "the controller kept running"
    log = nodes.log_text(proc)
    assert proc.returncode != 0
    assert "Traceback" not in log
    errors = [line for line in log.splitlines() if "error" in line.lower()]
    assert len(errors) == 1 and expect in errors[0], log
