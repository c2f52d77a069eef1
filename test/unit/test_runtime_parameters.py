"""contract.controller: every default passes its own check; config/ddarm_idic.yaml repeats every
default of the controller; config/real_arm.yaml names only parameters that exist, with values
their checks accept (and the real-arm choices: realtime mode, system clock, hold)."""

import yaml

from conftest import REPO
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.contract.controller import controller_parameters

MODEL = {"arm", "urdf_path", "locked_joints", "ee_frame", "task", "task_axes", "gravity", "joints",
         "use_sim_time", "model_source"}


def specs():
    arm = load_arm_model()
    return {s.name: s for s in controller_parameters(arm, ["joint1", "joint2", "joint3"],
                                                     [200.0, 100.0, 40.0], lambda v: None)}


def section(name, node="idic_controller"):
    return yaml.safe_load((REPO / "config" / name).read_text())[node]["ros__parameters"]


def test_defaults_pass_their_checks():
    for spec in specs().values():
        assert spec.check is None or spec.check(spec.default) is None, spec.name
        if spec.range:
            assert spec.range[0] <= spec.default <= spec.range[1], spec.name


def test_demo_config_repeats_every_default():
    table, config = specs(), section("ddarm_idic.yaml")
    assert set(config) - MODEL == set(table)
    for name, spec in table.items():
        assert config[name] == spec.default, name


def test_real_arm_config_is_valid():
    table, config = specs(), section("real_arm.yaml")
    assert set(config) - MODEL <= set(table)
    for name, value in config.items():
        if name in table and table[name].check:
            assert table[name].check(value) is None, (name, value)
    assert config["mode"] == "realtime" and config["use_sim_time"] is False
    assert config["safe_command"] == "hold" and config["model_source"] == "robot_description"
