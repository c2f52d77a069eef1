"""Every simulator parameter fuzzed through set_parameters (wrong types, unset, negative, zero,
huge, non-finite): the node stays up, bad values are rejected with a reason and the old value
stays in force; read-only ones are refused. See test/param_fuzz.py."""

from conftest import wait_until
from param_fuzz import fuzz_node
from rclpy_peer import RosPeer

#: Values the simulator takes (everything else fuzzed must be rejected).
ACCEPTED = {
    "lockstep_timeout": {"zero"},  # [0, 3600] s: 0 = apply on_lockstep_timeout at once
    "duration": {"zero"},  # 0 = forever
    "wall_enabled": {"flipped"},
    "driver_rate_copies": {"flipped"},  # the control-rate copies on or off
    "wall_position": {"negative", "zero"},  # anywhere on the first task axis
    "wall_stiffness": {"zero"},  # 0 = no contact force
    "wall_point": {"length: empty"},  # empty (the default, with wall_normal): the paper's wall
    "wall_normal": {"length: empty"},
}


def test_simulator_survives_parameter_fuzzing(nodes, ros_env):
    sim = nodes.start("simulator")
    assert wait_until(lambda: "lockstep mode" in nodes.log_text(sim), timeout=30.0), nodes.log_text(sim)
    with RosPeer(ros_env) as peer:
        outcomes = fuzz_node(peer, "simulator", ACCEPTED)
        assert ("wall_stiffness", "nan") in outcomes and ("mode", "read-only") in outcomes
    assert sim.poll() is None, nodes.log_text(sim)
    assert "Traceback" not in nodes.log_text(sim)
