"""controller_law and the deprecated weighting: which law a tick runs, and which pairs contradict.

Every combination of the four laws and the three weighting values: empty or the law's own metric
(:data:`ddarm_idic.core.laws.LAW_WEIGHTING`) keeps the law; ``identity`` with the default law is the
older spelling of ``identity_weighting`` (what ``weighting: identity`` meant before controller_law);
everything else is a contradiction whose reason names both parameters.  The laws a node can reach
(what its warm-up runs) are those :func:`law_in_effect` gives for some weighting.
"""

import pytest

from ddarm_idic.core.laws import LAWS
from ddarm_idic.runtime.law_choice import law_cross_check, law_in_effect, reachable_laws

# (controller_law, weighting) -> the law run, or None for a contradiction; written out by hand
EXPECTED = {
    ("idic", ""): "idic",
    ("idic", "inertia"): "idic",
    ("idic", "identity"): "identity_weighting",
    ("identity_weighting", ""): "identity_weighting",
    ("identity_weighting", "identity"): "identity_weighting",
    ("identity_weighting", "inertia"): None,
    ("projected_osc", ""): "projected_osc",
    ("projected_osc", "inertia"): "projected_osc",
    ("projected_osc", "identity"): None,
    ("no_null_control", ""): "no_null_control",
    ("no_null_control", "inertia"): "no_null_control",
    ("no_null_control", "identity"): None,
}


def test_every_combination_is_covered():
    assert {law for law, _ in EXPECTED} == set(LAWS)


@pytest.mark.parametrize("law, weighting", sorted(EXPECTED))
def test_law_in_effect(law, weighting):
    got, why = law_in_effect(law, weighting)
    want = EXPECTED[(law, weighting)]
    assert got == want
    if want is None:
        assert why.startswith("weighting:") and f"'{weighting}'" in why and f"'{law}'" in why
        assert law_cross_check({"controller_law": law, "weighting": weighting, "alpha": 0.8}) == why
    else:
        assert why is None
        assert law_cross_check({"controller_law": law, "weighting": weighting}) is None


def test_reachable_laws_are_the_law_and_its_weighting_switch():
    for law in LAWS:
        reachable = {EXPECTED[(law, w)] for w in ("", "inertia", "identity")} - {None}
        assert reachable_laws(law)[0] == law
        assert set(reachable_laws(law)) == reachable
    assert reachable_laws("idic") == ["idic", "identity_weighting"]
