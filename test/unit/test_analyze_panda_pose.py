"""analyze on a 7-joint arm with a 6-D pose task: the signals recomputed from joint states and
the reference message (position rows, twist rows, orientation error, x_N' in the weighted
basis, x_Nd', contact force along a plane's normal) equal what the core's closed loop had at the
same ticks; the K_d-predicted force is computed for the contact plane."""

from pathlib import Path

import numpy as np

from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.core.scenario import panda_path, panda_scenario, run_scenario
from ddarm_idic.nodes.trajectory import trajectory_message
from ddarm_idic.analysis.run_metrics import metrics, recompute
from ddarm_idic.bag.reading import RunData, _reference

NS = 1_000_000_000


def test_recomputed_pose_signals_match_the_core_run():
    arm = load_named_arm("panda", "pose")
    config = panda_scenario(arm)
    config.duration = 2.8  # into the table (first contact at 2.67 s)
    core = run_scenario(arm, config)
    t_ns = np.round(core.t * NS).astype(np.int64)
    contact = config.wall
    # the wrench as the simulator publishes it: the plane's force in the base frame, per tick
    force = np.array([contact.force(core_p) for core_p in _origins(arm, core.q)])
    run = RunData(
        path=Path("synthetic"), storage="mcap", joint_names=list(arm.joint_names), t=t_ns, q=core.q,
        dq=core.dq, effort=core.tau, joint_state_count=len(t_ns), joint_state_span_ns=(t_ns[0], t_ns[-1]),
        wrench_t=t_ns, wrench_force=force, wrench_frame="panda_link0",
        references=[_reference(trajectory_message(panda_path(), 250.0, 0, "panda_link0"), 0)],
    )
    sig = recompute(run, arm, kappa=100.0, normal_axis=list(contact.normal), basis="weighted")
    assert sig.x.shape == (len(t_ns), 3) and sig.dx.shape == (len(t_ns), 6)
    assert np.abs(sig.x - core.x).max() < 1e-12
    assert np.abs(sig.dx - core.dx).max() < 1e-10
    assert np.abs(sig.x_d - core.x_d).max() < 1e-9
    assert np.abs(sig.dx_d - core.dx_d).max() < 1e-7
    assert np.abs(sig.orientation_error - core.orientation_error).max() < 1e-9
    assert np.abs(sig.dx_N - core.dx_N).max() < 1e-9  # the same weighted basis, transported alike
    assert np.abs(sig.dx_Nd - core.dx_Nd).max() < 1e-6
    touching = np.linalg.norm(core.f, axis=1) > 0
    assert touching.sum() > 10
    assert np.allclose(sig.normal_force[touching], np.linalg.norm(core.f[touching], axis=1))

    gains = config.gains
    out = metrics(sig, run, 100.0, "inertia", 250.0, 1.0, arm=arm,
                  contact={"point": contact.point, "stiffness": contact.stiffness, "alpha": gains.alpha,
                           "Kd": gains.Kd, "Bd": gains.Bd})
    assert out["task"]["n"] == 7 and out["task"]["m"] == 6 and out["task"]["r"] == 1
    before = out["orientation_error_rad"]["before_contact"]["max"]
    assert abs(before - core.max_free_motion_orientation_error()) < 1e-9
    assert abs(out["tracking_error_m"]["before_contact"]["max"] - core.max_free_motion_error()) < 1e-12
    predicted = out["contact_force"]["contact_mean_predicted_N"]
    assert predicted > 0.0 and np.isfinite(out["contact_force"]["contact_mean_at_states_N"])


def _origins(arm, q):
    from ddarm_idic.core.kinematics import end_effector_pose

    return [end_effector_pose(arm, qi)[0] for qi in q]
