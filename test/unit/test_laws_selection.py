"""Choosing the control law: IdicController(law=...), the older weighting=..., ScenarioConfig.law.

The four names select four different torques at the same state; a wrong name or a law with
a contradicting weighting is a ValueError naming the choices; the default and
weighting="inertia" are IDIC; setting ``weighting`` (as the controller node does, also in its
warm-up loop) moves between W = H and W = I and back to the W = H law chosen before.
"""

import numpy as np
import pytest

from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.core.controller import IdicController
from ddarm_idic.core.laws import LAWS
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from core_cases import ARM, random_cases

CASE = random_cases(1, seed=119)[0]


def torque(controller):
    q, dq, reference, _, _, f = CASE
    controller.reset()
    return controller.compute(q, dq, f, reference).tau_unclipped


def test_four_laws_give_four_torques_and_the_default_is_idic():
    taus = {law: torque(IdicController(ARM, law=law)) for law in LAWS}
    assert set(LAWS) == {"idic", "identity_weighting", "projected_osc", "no_null_control"}
    for a in LAWS:
        for b in LAWS:
            if a < b:
                assert np.abs(taus[a] - taus[b]).max() > 1e-6, (a, b)
    assert np.array_equal(torque(IdicController(ARM)), taus["idic"])
    assert np.array_equal(torque(IdicController(ARM, weighting="inertia")), taus["idic"])
    assert np.array_equal(torque(IdicController(ARM, weighting="identity")), taus["identity_weighting"])
    assert IdicController(ARM).law == "idic"


def test_bad_names_and_contradictions_are_rejected():
    with pytest.raises(ValueError, match="law must be one of"):
        IdicController(ARM, law="osc")
    with pytest.raises(ValueError, match="weighting must be one of"):
        IdicController(ARM, weighting="diagonal")
    with pytest.raises(ValueError, match="uses weighting 'inertia'"):
        IdicController(ARM, weighting="identity", law="projected_osc")
    controller = IdicController(ARM)
    with pytest.raises(ValueError, match="law must be one of"):
        controller.law = "pd"
    assert controller.law == "idic"


def test_weighting_round_trip_keeps_the_chosen_law():
    controller = IdicController(ARM, law="projected_osc")
    assert controller.weighting == "inertia"
    controller.weighting = "identity"
    assert controller.law == "identity_weighting"
    controller.weighting = "inertia"
    assert controller.law == "projected_osc"
    controller.weighting = "inertia"  # unchanged metric: unchanged law
    assert controller.law == "projected_osc"


def test_scenario_config_runs_the_chosen_law():
    short = dict(duration=0.4, gains=ImpedanceGains())
    results = {law: run_scenario(ARM, ScenarioConfig(law=law, **short)) for law in ("idic", "no_null_control")}
    # the path starts at a manipulability optimum: IDIC follows the null reference, no_null_control not
    for law, result in results.items():
        assert np.isfinite(result.tau).all(), law
    err = {law: np.abs(r.dx_N - r.dx_Nd).max() for law, r in results.items()}
    assert err["no_null_control"] > 10 * err["idic"]
    older = run_scenario(ARM, ScenarioConfig(weighting="identity", **short))
    newer = run_scenario(ARM, ScenarioConfig(law="identity_weighting", **short))
    assert np.array_equal(older.tau, newer.tau)
    with pytest.raises(ValueError, match="uses weighting"):
        run_scenario(ARM, ScenarioConfig(law="no_null_control", weighting="identity", **short))
