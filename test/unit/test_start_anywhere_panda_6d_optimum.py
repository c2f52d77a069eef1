"""Start from wherever the arm is (docs/equations.md): the Panda position task (r = 4) started at
rest at another hand-down posture, the 6-D (pose task) manipulability optimum at the circle's
start, through the controller runtime against the simulator (lockstep ticks, the trajectory
node's 250 Hz points, start delay 0.5 s).  With null_ramp_time 1 s and null_speed_limit
2 rad/s: no tick with a torque at its limit (before the clip), tracking error <= 0.05 mm before
the first contact.  Without them the first ticks saturate joint 2 (87 N m) and the error before
contact is over 1 mm."""

import numpy as np

from robust_cases import NULL_RAMP_TIME, NULL_SPEED_LIMIT, panda_hand_down_6d_optimum
from runtime_closed_loop import at_limit, before_contact, make_runtime, run, sampled
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.core.scenario import panda_path, panda_table
from ddarm_idic.core.simulation import ArmSimulator


def from_6d_optimum(**options):
    arm = load_named_arm("panda", "position")
    path = panda_path()
    reference = sampled(lambda t: path.sample(t), path.duration)
    runtime = make_runtime(arm, null_basis="weighted", **options)
    sim = ArmSimulator(arm, panda_table(), np.array(panda_hand_down_6d_optimum()), dt=4e-5)
    rec = run(runtime, sim, 4.0, reference, start_ns=500_000_000)
    error = np.array([np.linalg.norm(e) for e in rec.error])
    return arm, rec, error


def test_6d_optimum_start_bounded_and_the_task_untouched():
    arm, rec, error = from_6d_optimum(null_ramp_time=NULL_RAMP_TIME,
                                      null_speed_limit=NULL_SPEED_LIMIT)
    free = before_contact(rec)
    assert free.sum() < len(rec.t)  # it reached the table
    assert not at_limit(rec, arm.effort_limits).any(), (np.abs(rec.tau) / arm.effort_limits).max()
    assert error[free].max() <= 0.05e-3, error[free].max()
    print(f"6-D optimum start: max |tau|/limit {(np.abs(rec.tau) / arm.effort_limits).max():.2f}, "
          f"before contact {error[free].max() * 1e3:.4f} mm")


def test_without_the_options_the_first_ticks_saturate():
    arm, rec, error = from_6d_optimum()
    saturated = np.flatnonzero(at_limit(rec, arm.effort_limits))
    assert saturated.size >= 5 and saturated[0] == 0
    assert error[before_contact(rec)].max() > 1e-3
