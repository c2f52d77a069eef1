"""Every ``config/*.yaml`` against the parameter specs (ddarm_idic/contract/): each key of a node's
section is a parameter that node declares, each value has the declared type (a 6 where a double is
declared is a different parameter to ROS), lies in the declared range and passes the spec's check
and the node's cross-check, for the arm the section's model parameters choose; and
config/ddarm_idic.yaml sets every parameter of its nodes to the spec default."""

import math

import pytest
import yaml
from conftest import REPO

from ddarm_idic.contract.catalogue import CROSS_CHECKS, MODEL_NODES, NODES, node_parameters
from ddarm_idic.contract.model import MODEL_PARAMETER_NAMES, MODEL_PARAMETERS, load_model
from ddarm_idic.contract.parameters import type_of

CONFIGS = sorted((REPO / "config").glob("*.yaml"))
SCALAR = {"bool": bool, "integer": int, "double": float, "string": str}


def sections():
    for path in CONFIGS:
        for node, section in yaml.safe_load(path.read_text()).items():
            yield path.name, node, section["ros__parameters"]


def specs_for(node, values):
    """The node's specs for the arm and joints its section chooses (defaults for the rest)."""
    if node not in MODEL_NODES:
        return node_parameters(node)
    model = {spec.name: spec.default for spec in MODEL_PARAMETERS}
    model.update({k: v for k, v in values.items() if k in MODEL_PARAMETER_NAMES})
    arm = load_model(model, overridden=set(values))
    return node_parameters(node, arm, list(model["joints"]))


def type_error(spec, value):
    """Why ``value`` is not of the spec's ROS type (None: it is)."""
    if spec.type.endswith("_array"):
        element = SCALAR[spec.type[: -len("_array")]]
        if not isinstance(value, list):
            return f"a list expected, got {value!r}"
        bad = [v for v in value if type(v) is not element]
        return f"{spec.type} expected, elements {bad}" if bad else None
    return None if type(value) is SCALAR[spec.type] else f"{spec.type} expected, got {value!r}"


def test_there_are_config_files_with_every_node():
    assert {p.name for p in CONFIGS} >= {"ddarm_idic.yaml", "panda.yaml", "real_arm.yaml"}
    assert {node for _, node, _ in sections()} == set(NODES)


@pytest.mark.parametrize("name, node, values", list(sections()),
                         ids=[f"{n}:{node}" for n, node, _ in sections()])
def test_every_key_is_a_declared_parameter_with_a_valid_value(name, node, values):
    specs = {spec.name: spec for spec in specs_for(node, values)}
    unknown = sorted(set(values) - set(specs))
    assert not unknown, f"{name}: {node} declares no {unknown}"
    for key, value in values.items():
        spec = specs[key]
        why = type_error(spec, value)
        assert why is None, f"{name}: {node}.{key}: {why}"
        if spec.range is not None:
            low, high = spec.range
            assert low <= value <= high and math.isfinite(value), f"{name}: {node}.{key} {value}"
        if spec.check is not None:
            assert spec.check(value) is None, f"{name}: {node}.{key}: {spec.check(value)}"
    cross = CROSS_CHECKS.get(node)
    if cross is not None:
        merged = {spec.name: spec.default for spec in specs.values()}
        merged.update(values)
        assert cross(merged) is None, f"{name}: {node}: {cross(merged)}"


def test_the_demo_config_sets_every_parameter_to_its_default():
    config = yaml.safe_load((REPO / "config" / "ddarm_idic.yaml").read_text())
    for node, section in config.items():
        values = section["ros__parameters"]
        specs = specs_for(node, values)
        assert sorted(values) == sorted(spec.name for spec in specs), node
        for spec in specs:
            value = values[spec.name]
            assert value == spec.default, (node, spec.name, value, spec.default)
            if value != []:  # an empty list has no element type to compare
                assert type_of(value) == spec.type, f"{node}.{spec.name}: {type_of(value)}"


def test_a_wrong_type_a_bad_value_and_an_unknown_key_are_caught():
    specs = {spec.name: spec for spec in node_parameters("simulator")}
    assert type_error(specs["duration"], 6) is not None  # an integer for a double
    assert type_error(specs["joints"], ["joint1", 2]) is not None
    assert type_error(specs["wall_point"], []) is None
    assert specs["on_lockstep_timeout"].check("explode") is not None
    assert "initial_ee_positon" not in specs  # a misspelt key names no parameter
