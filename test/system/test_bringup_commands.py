"""bringup's process plan, executable lookup, summary parsing and scenario figures (no DDS)."""

import argparse
import math
from pathlib import Path

import pytest
from conftest import CONFIG, executable

from ddarm_idic.cli import bringup


# the controller of the simulated setup takes the simulator's control-rate copies
CONTROLLER_REMAP_ARGS = ["-r", "/joint_states:=/simulator/driver_rate/joint_states",
                         "-r", "/ft_sensor/wrench:=/simulator/driver_rate/wrench"]


def test_controller_remaps_name_the_simulators_copies():
    from ddarm_idic.contract.topics import DRIVER_RATE_STATES, DRIVER_RATE_WRENCH

    assert dict(bringup.CONTROLLER_REMAPPINGS) == {
        "/joint_states": DRIVER_RATE_STATES.name, "/ft_sensor/wrench": DRIVER_RATE_WRENCH.name}


def args(**kw):
    base = dict(params_file=CONFIG, mode="lockstep", duration=None, record=None, out=None,
                sigint_timeout=3.0, sigterm_timeout=1.5, match_timeout=30.0)
    base.update(kw)
    return argparse.Namespace(**base)


def test_lockstep_plan_with_duration():
    plan = dict(bringup.Bringup(args(duration=6.6)).commands(Path("/opt/bin")))
    assert list(plan) == ["trajectory", "simulator", "idic_controller"]
    for name, cmd in plan.items():
        assert cmd[:4] == [f"/opt/bin/{name}", "--ros-args", "--params-file", str(CONFIG)]
    # the control-rate copies start off: bringup turns them on once the controller has the path
    assert plan["simulator"][4:] == ["-p", "mode:=lockstep", "-p", "driver_rate_copies:=false",
                                     "-p", "duration:=6.6"]
    assert plan["idic_controller"][4:] == ["-p", "mode:=lockstep", "-p", "wait_for_reference:=true",
                                           *CONTROLLER_REMAP_ARGS]


def test_realtime_plan_uses_the_realtime_controller_and_a_float_duration():
    plan = dict(bringup.Bringup(args(mode="realtime", duration=6, record="/tmp/bag")).commands(Path("/b")))
    assert list(plan) == ["recorder", "trajectory", "simulator", "idic_controller"]
    assert plan["idic_controller"][4:] == ["-p", "mode:=realtime", *CONTROLLER_REMAP_ARGS]
    # a double; the real-time clock starts once discovery has matched the controller and trajectory,
    # and (recording) no step before the recorder is matched
    assert plan["simulator"][4:] == ["-p", "mode:=realtime", "-p", "wait_for_subscribers:=[/joint_states,/ft_sensor/wrench]",
                                     "-p", "wait_for_peers:=true", "-p", "duration:=6.0"]
    assert plan["recorder"][4:] == ["-p", "output:=/tmp/bag"]


def test_executables_are_found_next_to_bringup_or_the_interpreter(monkeypatch, tmp_path):
    # the venv's console scripts (make test), the colcon install (colcon test)
    assert bringup.find_executable_dir() == Path(executable("simulator")).parent
    for name in bringup.NODES:
        (tmp_path / name).write_text("#!/bin/sh\n")
    monkeypatch.setattr("sys.argv", [str(tmp_path / "bringup")])
    assert bringup.find_executable_dir() == tmp_path  # e.g. lib/ddarm_idic on a ROS install
    with pytest.raises(FileNotFoundError):
        bringup.find_executable_dir(("no_such_node",))


def test_summary_line_is_parsed():
    line = ("[INFO] [1797287000.1] [simulator]: summary steps=165000 sim_time_s=6.6 wall_time_s=20.5 "
            "peak_contact_force_N=135.1 first_contact_time_s=3.1696 commands=1650\n")
    values = bringup.parse_summary(line)
    assert values["steps"] == 165000 and values["peak_contact_force_N"] == 135.1
    assert values["first_contact_time_s"] == 3.1696
    assert bringup.parse_summary("[INFO] [1.0] [idic_controller]: summary x=1") is None


def test_free_motion_error_stops_at_the_first_contact():
    metrics = bringup.Metrics()

    class V:  # the attributes the callbacks read
        def __init__(self, t_ns, x, force=False):
            self.header = type("H", (), {"stamp": type("S", (), {"sec": t_ns // 10**9, "nanosec": t_ns % 10**9})()})()
            vec = type("X", (), {"x": x, "y": 0.0, "z": 0.0})()
            if force:
                self.wrench = type("W", (), {"force": vec})()
            else:
                self.vector = vec

    for k, e in enumerate([1e-5, 3e-5, 2e-5, 5e-3, 1e-3]):  # contact from tick 3 on
        metrics.on_error(V(k * 4_000_000, e))
        metrics.on_force(V(k * 4_000_000, 0.0 if k < 3 else 40.0 + k, force=True))
    from_topics = metrics.figures(None)
    assert from_topics["max_free_motion_error_m"] == 3e-5
    assert from_topics["first_contact_time_s"] == 0.012
    assert from_topics["peak_contact_force_N"] == 44.0
    # the simulator's (per-step) first contact and peak take precedence
    sim = {"first_contact_time_s": 0.0111, "peak_contact_force_N": 61.0}
    from_sim = metrics.figures(sim)
    assert from_sim["max_free_motion_error_m"] == 3e-5 and from_sim["first_contact_source"] == "simulator"
    assert from_sim["peak_contact_force_N"] == 61.0 and from_sim["peak_contact_force_at_ticks_N"] == 44.0
    assert from_sim["contact_force_at_path_midpoint_N"] is None  # no reference received
    ref = type("R", (), {})()
    ref.header = V(0, 0.0).header  # path starts at 0
    ref.points = [type("P", (), {"time_from_start": type("D", (), {"sec": 0, "nanosec": 16_000_000})()})()]
    metrics.on_reference(ref)  # 16 ms long: midpoint at 8 ms, tick 2
    assert metrics.figures(sim)["contact_force_at_path_midpoint_N"] == 0.0
    assert metrics.figures(sim)["path_midpoint_time_s"] == 0.008
    no_contact = metrics.figures({"first_contact_time_s": math.inf, "peak_contact_force_N": 0.0})
    assert no_contact["first_contact_time_s"] == 0.012  # from the controller's force then


def test_with_a_recorder_the_simulator_waits_for_it_on_the_state_topics_it_records(tmp_path):
    plan = dict(bringup.Bringup(args(record="/tmp/bag")).commands(Path("/b")))
    assert list(plan) == ["recorder", "trajectory", "simulator", "idic_controller"]
    assert plan["simulator"][4:] == ["-p", "mode:=lockstep", "-p", "wait_for_subscribers:=[/joint_states,/ft_sensor/wrench]",
                                     "-p", "driver_rate_copies:=false"]
    # a recorder that records neither (the Panda test's topics): no wait, which would never end
    params = tmp_path / "p.yaml"
    params.write_text("recorder:\n  ros__parameters:\n    topics: [/idic/contact_force, /clock]\n")
    plan = dict(bringup.Bringup(args(record="/tmp/bag", params_file=params)).commands(Path("/b")))
    assert not any(a.startswith("wait_for_subscribers") for a in plan["simulator"])
