"""runtime.gain_staging: Bd/Kd as a full matrix or a diagonal, symmetric positive definite and
bounded; per-joint lists; staged values are taken whole, once, by the next tick."""

import math
import threading

import numpy as np

from ddarm_idic.contract.parameters import finite_list as finite_list_check
from ddarm_idic.contract.parameters import per_joint as per_joint_check
from ddarm_idic.core.laws import ImpedanceGains
from ddarm_idic.runtime.gain_staging import GainStaging, gain_matrix, gains_with


def test_gain_matrix_formats_and_checks():
    np.testing.assert_array_equal(gain_matrix([900.0, 800.0], 2)[0], np.diag([900.0, 800.0]))
    np.testing.assert_array_equal(gain_matrix([80.0, 5.0, 5.0, 70.0], 2)[0], [[80.0, 5.0], [5.0, 70.0]])
    for bad, why in (
        ([1.0, 2.0, 3.0], "must have 4 values"),
        ([900.0, math.nan, 0.0, 900.0], "finite"),
        ([100.0, 50.0, 0.0, 100.0], "symmetric"),
        ([100.0, 0.0, 0.0, -5.0], "positive definite"),
        ([2e9, 2e9], "<= 1e+09"),
        ([True, 1.0], "numbers"),
    ):
        matrix, reason = gain_matrix(bad, 2)
        assert matrix is None and why in reason, (bad, reason)


def test_per_joint_and_finite_list_checks():
    check = per_joint_check(["a", "b"], upper=[200.0, 100.0])
    assert check([200.0, 50.0]) is None
    assert "exceeds the URDF effort limit" in check([300.0, 50.0])
    assert "> 0" in check([0.0, 50.0])
    assert "2 values" in check([1.0])
    assert per_joint_check(["a", "b"], allow_zero=True)([0.0, 0.0]) is None
    assert finite_list_check(6)([0.0] * 6) is None
    assert "finite" in finite_list_check(6)([0.0] * 5 + [math.inf])


def test_staged_values_are_taken_whole_by_the_next_tick():
    staging = GainStaging()
    assert staging.take() == {}
    staging.stage({"Kd": [1000.0, 1000.0]})
    staging.stage({"alpha": 0.5, "Bd": [70.0, 70.0]})
    staged = staging.take()
    assert staged == {"Kd": [1000.0, 1000.0], "alpha": 0.5, "Bd": [70.0, 70.0]}
    assert staging.take() == {}
    gains = gains_with(ImpedanceGains(), staged, 2)
    assert gains.alpha == 0.5 and gains.beta_N == 20.0
    np.testing.assert_array_equal(gains.Kd, np.diag([1000.0, 1000.0]))
    np.testing.assert_array_equal(gains.Bd, np.diag([70.0, 70.0]))


def test_staging_from_another_thread_is_never_split():
    staging = GainStaging()
    seen = []

    def writer():
        for k in range(2000):
            staging.stage({"alpha": float(k), "kappa": float(k)})

    thread = threading.Thread(target=writer)
    thread.start()
    while thread.is_alive() or seen == []:
        staged = staging.take()
        if staged:
            seen.append(staged)
    thread.join()
    seen.append(staging.take() or seen[-1])
    assert all(s["alpha"] == s["kappa"] for s in seen)  # both halves of one change together
