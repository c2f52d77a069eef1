"""A controller_law that is not a law, or a (deprecated) weighting that contradicts the law, stops the
controller at start with exit code 2 and one error line naming the parameter and the choices."""

import pytest

from conftest import wait_until


@pytest.mark.parametrize("args, expect", [
    (["controller_law:=projected_osc", "weighting:=identity"],
     ["weighting", "'identity' contradicts controller_law 'projected_osc'"]),
    (["controller_law:=identity_weighting", "weighting:=inertia"],
     ["weighting", "'inertia' contradicts controller_law 'identity_weighting'"]),
    (["controller_law:=osc"], ["controller_law", "must be one of", "no_null_control", "'osc'"]),
])
def test_contradiction_is_a_startup_error(nodes, args, expect):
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
