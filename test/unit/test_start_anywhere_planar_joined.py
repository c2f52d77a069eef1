"""Start from wherever the arm is (docs/equations.md): the paper's planar arm started at rest at
q = (1.2, -2.0, -1.4) rad, 36 mm from the circle's start and far from the manipulability
optimum; the controller runtime joins it to the paper's circle (join_max_acceleration 0.5 m/s^2)
and climbs the manipulability from there.  With null_ramp_time 1 s and null_speed_limit 2 rad/s:
no tick with a torque at its limit, the error to the tracked target <= 0.05 mm before the first
contact; the null motion reaches the paper's optimum posture (m within 1 % of the paper run's at
the same point of the circle)."""

import numpy as np

from robust_cases import NULL_RAMP_TIME, NULL_SPEED_LIMIT
from runtime_closed_loop import at_limit, before_contact, make_runtime, run, sampled
from ddarm_idic.core.contact import Wall
from ddarm_idic.core.kinematics import end_effector_position, jacobian
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.objectives.manipulability import manipulability
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.core.simulation import ArmSimulator
from ddarm_idic.core.trajectory import CirclePath

Q0 = np.array([1.2, -2.0, -1.4])


def test_planar_start_joined_bounded_and_tracked():
    arm = load_arm_model()
    path = CirclePath()
    assert np.linalg.norm(end_effector_position(arm, Q0) - path.start) > 0.03
    runtime = make_runtime(arm, null_ramp_time=NULL_RAMP_TIME, null_speed_limit=NULL_SPEED_LIMIT,
                           join_max_acceleration=0.5)
    sim = ArmSimulator(arm, Wall(), Q0, dt=4e-5)
    rec = run(runtime, sim, 3.5, sampled(path.sample, path.duration), start_ns=500_000_000)
    assert "joined from the arm" in runtime.logger.text()
    error = np.array([np.linalg.norm(e) for e in rec.error])
    free = before_contact(rec)
    assert free.sum() < len(rec.t)
    assert not at_limit(rec, arm.effort_limits).any(), (np.abs(rec.tau) / arm.effort_limits).max()
    assert error[free].max() <= 0.05e-3, error[free].max()
    m_end = manipulability(jacobian(arm, rec.q[free][-1]))
    paper = run_scenario(arm, ScenarioConfig())  # from the optimum, the path 0.5 s earlier
    m_paper = paper.manipulability[paper.t < paper.first_contact_time()][-1]
    assert abs(m_end - m_paper) <= 0.01 * m_paper, (m_end, m_paper)
    print(f"planar start: max |tau|/limit {(np.abs(rec.tau) / arm.effort_limits).max():.2f}, "
          f"before contact {error[free].max() * 1e3:.4f} mm, m at contact {m_end:.4f} "
          f"(paper run {m_paper:.4f})")
