"""The checks of the controller's new parameters (contract/controller.py; the node rejects a value
when its check gives a reason, docs/faults.md): payload_mass in [0, 1000] kg; payload_com 3
finite values within +-10 m; payload_inertia 6 finite values of a positive semi-definite matrix
that satisfies the triangle inequality; singular_threshold in
[0, 10]; null_speed_limit in [0, 100] rad/s; null_ramp_time in [0, 60] s; each with the reason.
The defaults (all off) pass, and a good tool passes."""

import math

import pytest

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.contract.controller import controller_parameters

BAD = {
    "payload_mass": [-1.0, 1001.0, math.nan, math.inf, True, "1.5"],
    "payload_com": [[0.0, 0.0], [0.0] * 4, [11.0, 0.0, 0.0], [math.nan, 0.0, 0.0],
                    [0.0, 0.0, -math.inf], [1, 0, 0]],
    "payload_inertia": [[0.0] * 5, [-0.01, 0.01, 0.01, 0.0, 0.0, 0.0],
                        [0.01, 0.01, 0.05, 0.0, 0.0, 0.0], [0.01, 0.01, 0.01, 0.02, 0.0, 0.0],
                        [math.nan] + [0.0] * 5, [2000.0] * 3 + [0.0] * 3],
    "singular_threshold": [-0.01, 11.0, math.inf],
    "null_speed_limit": [-1.0, 101.0, math.nan],
    "null_ramp_time": [-1.0, 61.0, math.inf],
}
GOOD = {
    "payload_mass": [0.0, 1.5, 1000.0],
    "payload_com": [[0.0, 0.0, 0.05], [-10.0, 10.0, 0.0]],
    "payload_inertia": [[0.0] * 6, [0.0019, 0.0019, 0.0012, 0.0, 0.0, 0.0],
                        [0.01, 0.01, 0.02, 0.0, 0.0, 0.0]],
    "singular_threshold": [0.0, 0.2],
    "null_speed_limit": [0.0, 2.0],
    "null_ramp_time": [0.0, 1.0],
}


@pytest.fixture(scope="module")
def specs():
    arm = load_arm_model()
    return {s.name: s for s in controller_parameters(arm, ["j1", "j2", "j3"],
                                                     [200.0, 100.0, 40.0], lambda v: None)}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_values_rejected_with_the_reason(specs, name):
    spec = specs[name]
    assert spec.check(spec.default) is None and not spec.read_only
    for value in BAD[name]:
        why = spec.check(value)
        assert isinstance(why, str) and why, (name, value)
    for value in GOOD[name]:
        assert spec.check(value) is None, (name, value, spec.check(value))


def test_defaults_are_off(specs):
    for name in ("payload_mass", "singular_threshold", "null_speed_limit", "null_ramp_time"):
        assert specs[name].default == 0.0
    assert specs["payload_com"].default == [0.0] * 3
    assert specs["payload_inertia"].default == [0.0] * 6
    assert specs["ft_tool_compensation"].default is False
