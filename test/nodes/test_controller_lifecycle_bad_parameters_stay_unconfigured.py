"""A managed controller (autostart:=false) with a bad parameter file (stop_ramp_time: 0.0, outside
(0, 10] s) fails configure with the reason (in its log and on ~/status, level ERROR) and stays
unconfigured, alive, with nothing of a configuration (no command publisher); a second configure
fails the same way (the override is read when the node starts).  A shutdown from there ends the
process with code 0.  An ``autostart`` that is not a bool is one error line and exit code 2."""

from diagnostic_msgs.msg import DiagnosticStatus

from conftest import CONFIG, wait_until
from lifecycle_client import change_state, lifecycle_state
from rclpy_peer import RosPeer
from test_controller_harness import LATCHED

CTL = "idic_controller"
REASON = "stop_ramp_time: must be in (0.0, 10.0], got 0.0"


def failures(text):
    return [line for line in text.splitlines()
            if "configure failed: parameter 'stop_ramp_time'" in line and REASON in line]


def test_bad_parameter_file_fails_configure_and_the_node_stays_unconfigured(nodes, ros_env,
                                                                           tmp_path):
    text = CONFIG.read_text()
    assert text.count("stop_ramp_time: 0.1 ") == 1
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("stop_ramp_time: 0.1 ", "stop_ramp_time: 0.0 "))
    ctl = nodes.start(CTL, "-p", "autostart:=false", params_file=bad)
    log = lambda: nodes.log_text(ctl)  # noqa: E731
    with RosPeer(ros_env) as peer:
        statuses = []
        peer.node.create_subscription(DiagnosticStatus, f"/{CTL}/status", statuses.append, LATCHED)
        assert wait_until(lambda: lifecycle_state(peer, CTL) == "unconfigured", 90.0), log()
        for attempt in range(2):
            assert not change_state(peer, CTL, "configure"), log()
            assert lifecycle_state(peer, CTL) == "unconfigured"
            assert wait_until(lambda: len(failures(log())) == attempt + 1, 30.0), log()
            assert wait_until(lambda: statuses and REASON in statuses[-1].message, 30.0)
            status = statuses[-1]
            assert status.level == DiagnosticStatus.ERROR
            assert {kv.key: kv.value for kv in status.values} == {"lifecycle": "unconfigured"}
        assert ctl.poll() is None, log()
        assert "IDIC controller ready" not in log()
        assert peer.node.count_publishers("/effort_controller/commands") == 0
        assert change_state(peer, CTL, "shutdown"), log()
        assert ctl.wait(timeout=60.0) == 0, log()
    assert "Traceback" not in log()


def test_autostart_not_a_bool_is_one_error_line(nodes):
    ctl = nodes.start(CTL, "-p", "autostart:=5")
    assert ctl.wait(timeout=60.0) == 2, nodes.log_text(ctl)
    errors = [line for line in nodes.log_text(ctl).splitlines() if "error" in line.lower()]
    assert len(errors) == 1 and "parameter 'autostart' must be a bool" in errors[0], errors
