"""The robust options change nothing where they do not act, bit for bit: the paper's scenario
(its sigma_min(J) never below 0.224 m, its null reference never above 0.5 rad/s) run with
singular_threshold 0.2 m and null_speed_limit 50 rad/s gives the very torques, states and
forces of the default run (paper numbers 0.0132 mm / 135.13 N unchanged); a payload of 0 kg
declared and carried is no payload."""

import numpy as np

from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.payload import Payload
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario


def test_inactive_options_leave_the_paper_run_bit_for_bit():
    arm = load_arm_model()
    default = run_scenario(arm, ScenarioConfig())
    assert round(default.max_free_motion_error() * 1e3, 4) == 0.0132
    assert round(default.peak_contact_force(), 2) == 135.13
    for options in (dict(singular_threshold=0.2, null_speed_limit=50.0),
                    dict(payload=Payload(), plant_payload=Payload())):
        run = run_scenario(arm, ScenarioConfig(**options))
        for field in ("tau", "q", "dq", "x", "dx_Nd", "f_sim"):
            assert np.array_equal(getattr(run, field), getattr(default, field)), (options, field)
