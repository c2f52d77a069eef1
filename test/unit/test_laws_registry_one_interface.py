"""The registry of control laws: every law is a ``ControlLaw`` in a file of its own
(``core/laws/<name>.py``), and LAWS, LAW_WEIGHTING, LAW_DESCRIPTIONS are read off the laws
(written out here by hand, as the node's parameter description and the docs use them)."""

import inspect
from pathlib import Path

from ddarm_idic.core.laws import (
    DEFAULT_LAW,
    LAW_BY_NAME,
    LAW_DESCRIPTIONS,
    LAW_WEIGHTING,
    LAWS,
    ControlLaw,
)

EXPECTED = {
    "idic": ("inertia", "IDIC, W = H (eqs. 28-29)", False),
    "identity_weighting": ("identity", "W = I (eq. 23, M_Ed = Lambda_E)", False),
    "projected_osc": (
        "inertia", "operational-space impedance + dynamically consistent null projection", True),
    "no_null_control": ("inertia", "eq. 28 with tau_N = 0", True),
}


def test_registry_lists_the_four_laws_in_order():
    assert LAWS == ("idic", "identity_weighting", "projected_osc", "no_null_control")
    assert DEFAULT_LAW == "idic"


def test_each_law_is_a_control_law_in_its_own_file():
    for name, law in LAW_BY_NAME.items():
        assert isinstance(law, ControlLaw)
        assert law.name == name
        assert Path(inspect.getfile(type(law))).name == f"{name}.py"


def test_metadata_comes_from_the_laws():
    for name, (weighting, description, position_only) in EXPECTED.items():
        assert LAW_WEIGHTING[name] == weighting
        assert LAW_DESCRIPTIONS[name] == description
        assert LAW_BY_NAME[name].position_manipulability_only is position_only
        assert LAW_BY_NAME[name].fits(False, "manipulability")
        assert LAW_BY_NAME[name].fits(True, "joint_centre") is not position_only
