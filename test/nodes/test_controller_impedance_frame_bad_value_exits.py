"""An impedance_frame that is not base | end_effector, or end_effector for task rows the hand's
rotation does not map onto themselves (the planar arm's x alone), stops the controller at start
with exit code 2 and one error line naming the parameter and the reason; base on that task runs."""

import pytest

from conftest import wait_until


@pytest.mark.parametrize("args, expect", [
    (["impedance_frame:=tool"], ["impedance_frame", "must be one of ['base', 'end_effector']"]),
    (["impedance_frame:=end_effector", "task_axes:=[x]", "Bd:=[60.0]", "Kd:=[900.0]"],
     ["impedance_frame", "task rows [0] are not closed under the end-effector's rotation"]),
])
def test_bad_impedance_frame_is_a_startup_error(nodes, args, expect):
    ros_args = [item for arg in args for item in ("-p", arg)]
    proc = nodes.start("idic_controller", *ros_args)
    assert wait_until(lambda: proc.poll() is not None, 60.0), "the controller kept running"
    log = nodes.log_text(proc)
    assert proc.returncode == 2, log
    assert "Traceback" not in log
    errors = [line for line in log.splitlines() if "error" in line.lower()]
    assert len(errors) == 1, log
    for text in expect:
        assert text in errors[0], log


def test_base_frame_on_that_task_runs(nodes):
    proc = nodes.start("idic_controller", "-p", "task_axes:=[x]", "-p", "Bd:=[60.0]",
                       "-p", "Kd:=[900.0]")
    assert wait_until(lambda: "IDIC controller ready" in nodes.log_text(proc), 120.0), \
        nodes.log_text(proc)
    assert proc.poll() is None
    assert nodes.stop(proc) == 0
