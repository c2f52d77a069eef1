"""Runtime parameters of the simulator: bad values rejected with a reason, old values kept;
read-only parameters refused; good values (and use_sim_time) accepted."""

from conftest import wait_until
from rclpy_peer import RosPeer


def test_runtime_parameter_validation(nodes, ros_env):
    sim = nodes.start("simulator")
    with RosPeer(ros_env) as peer:
        assert wait_until(lambda: "lockstep mode" in nodes.log_text(sim), timeout=20.0)
        results = peer.set_parameters("simulator", {"on_lockstep_timeout": "explode"})
        assert not results[0].successful
        assert "on_lockstep_timeout: must be one of ['wait', 'zero_torque']" in results[0].reason
        results = peer.set_parameters("simulator", {"lockstep_timeout": -1.0})
        assert not results[0].successful and "out of range" in results[0].reason
        results = peer.set_parameters("simulator", {"mode": "realtime"})
        assert not results[0].successful and "read-only" in results[0].reason
        results = peer.set_parameters("simulator", {"wall_position": float("nan")})
        # rejected by the range (if wall_position has one) or by the finiteness check
        assert not results[0].successful
        assert "finite" in results[0].reason or "out of range" in results[0].reason
        assert peer.get_parameters(
            "simulator", ["on_lockstep_timeout", "lockstep_timeout", "mode", "wall_position"]
        ) == ["wait", 1.0, "lockstep", 0.65]

        results = peer.set_parameters(
            "simulator", {"lockstep_timeout": 2.5, "use_sim_time": False, "wall_position": 0.6}
        )
        assert all(r.successful for r in results), [r.reason for r in results]
        assert peer.get_parameters("simulator", ["lockstep_timeout", "wall_position"]) == [2.5, 0.6]
    assert wait_until(lambda: "parameters set: lockstep_timeout=2.5" in nodes.log_text(sim), timeout=5.0)
    assert sim.poll() is None
