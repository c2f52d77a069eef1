"""Every recorder parameter fuzzed through set_parameters (wrong types, unset, negative, zero,
huge, non-finite): the recorder stays up and still closes a readable bag, bad values are
rejected with a reason and the old value stays in force. See test/param_fuzz.py."""

from conftest import RECORDING_DEFAULTS, wait_until
from param_fuzz import fuzz_node
from rclpy_peer import RosPeer
from rosbags.rosbag2 import Reader

#: Values the recorder takes (everything else fuzzed must be rejected).
ACCEPTED = {"report_period": {"zero"}}  # 0 = no progress lines (the default)


def test_recorder_survives_parameter_fuzzing(nodes, ros_env, tmp_path):
    bag = tmp_path / "bag"
    rec = nodes.start("recorder", "-p", f"output:={bag}")
    assert wait_until(lambda: RECORDING_DEFAULTS in nodes.log_text(rec), 30), nodes.log_text(rec)
    with RosPeer(ros_env) as peer:
        outcomes = fuzz_node(peer, "recorder", ACCEPTED)
        assert ("output", "read-only") in outcomes and ("report_period", "nan") in outcomes
    assert rec.poll() is None, nodes.log_text(rec)
    assert nodes.stop(rec) == 0, nodes.log_text(rec)
    with Reader(bag) as reader:  # closed cleanly: metadata written, storage readable
        assert reader.message_count == 0 and reader.duration == 0
    assert "Traceback" not in nodes.log_text(rec)
