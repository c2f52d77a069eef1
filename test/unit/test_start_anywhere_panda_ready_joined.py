"""Start from wherever the arm is (docs/equations.md): the Panda position task started at rest at
Franka's ready posture, 0.15 m from the circle's start; the controller runtime joins the arm to
the circle itself (its reference joiner, join_max_acceleration 0.5 m/s^2) and climbs the
manipulability from there.  With null_ramp_time 1 s and null_speed_limit 2 rad/s: no tick with
a torque at its limit, the error to the target it tracks (the join, then the circle) <= 0.05 mm
before the first contact."""

import numpy as np

from robust_cases import NULL_RAMP_TIME, NULL_SPEED_LIMIT
from runtime_closed_loop import at_limit, before_contact, make_runtime, run, sampled
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.robots import PANDA_READY, load_named_arm
from ddarm_idic.core.scenario import panda_path, panda_table
from ddarm_idic.core.simulation import ArmSimulator


def test_ready_posture_joined_to_the_circle_bounded_and_tracked():
    arm = load_named_arm("panda", "position")
    path = panda_path()
    q0 = np.array(PANDA_READY)
    assert np.linalg.norm(end_effector_position(arm, q0) - path.start) > 0.1
    runtime = make_runtime(arm, null_basis="weighted", null_ramp_time=NULL_RAMP_TIME,
                           null_speed_limit=NULL_SPEED_LIMIT, join_max_acceleration=0.5)
    sim = ArmSimulator(arm, panda_table(), q0, dt=4e-5)
    rec = run(runtime, sim, 4.0, sampled(path.sample, path.duration), start_ns=500_000_000)
    assert "joined from the arm" in runtime.logger.text()
    error = np.array([np.linalg.norm(e) for e in rec.error])
    free = before_contact(rec)
    assert free.sum() < len(rec.t)
    assert not at_limit(rec, arm.effort_limits).any(), (np.abs(rec.tau) / arm.effort_limits).max()
    assert error[free].max() <= 0.05e-3, error[free].max()
    # on the circle itself once the join is over (1.5 s in), as tracked
    on_circle = rec.t >= 1.5
    circle = np.array([path.sample(t - 0.5)[0] for t in rec.t[on_circle]])
    assert np.linalg.norm(rec.x[on_circle] - circle, axis=1)[free[on_circle]].max() <= 0.05e-3
    print(f"ready start: max |tau|/limit {(np.abs(rec.tau) / arm.effort_limits).max():.2f}, "
          f"before contact {error[free].max() * 1e3:.4f} mm")
