"""A node's ``main`` wrapped by ``stops_on_sigint``: a KeyboardInterrupt that escapes it (rclpy's
SIGINT handler firing after the stop was handled) is exit status 0, not a traceback and -2; its
own exit codes and any other exception pass through."""

import pytest

from ddarm_idic.ros.executors import stops_on_sigint


def test_a_late_keyboard_interrupt_is_a_normal_stop():
    seen = []

    @stops_on_sigint
    def main(args=None):
        seen.append(args)
        raise KeyboardInterrupt

    assert main(["--ros-args"]) == 0
    assert seen == [["--ros-args"]]


def test_exit_codes_and_other_errors_pass_through():
    assert stops_on_sigint(lambda args=None: 2)() == 2

    @stops_on_sigint
    def broken(args=None):
        raise RuntimeError("a bug")

    with pytest.raises(RuntimeError, match="a bug"):
        broken()
