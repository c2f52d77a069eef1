"""Bad ~/target_pose, ~/target_twist and ~/wrench_reference messages through the nodes (the
Panda's pose task, lockstep): a non-finite number, a frame other than the base frame (the
wrench: other than the base and the end-effector frame), a quaternion that is not unit — each
rejected with a logged reason, the previous target and f_d kept: the reference ends exactly on
the one valid target, and in free space the valid f_d (9 N down) keeps the hand
alpha f_d / K_d = 8 mm past it (docs/equations.md), while the bad ones come and go."""

import numpy as np

from drive_harness import drive

TARGET = (0.45, 0.05, 0.6)
DOWN = (1.0, 0.0, 0.0, 0.0)
NAN, MS = float("nan"), 1_000_000
BAD = {  # tick (ms) -> (what to publish, the log line's reason)
    200: (lambda c: c.pose((NAN, 0.05, 0.6), DOWN), "rejected ~/target_pose: position[0] is not "
          "finite (nan); keeping the previous target"),
    240: (lambda c: c.pose((0.3, 0.0, 0.6), DOWN, frame="world"), "rejected ~/target_pose: "
          "frame_id 'world' is not the base frame 'panda_link0'"),
    280: (lambda c: c.pose((0.3, 0.0, 0.6), (0.9, 0.0, 0.0, 0.0)), "rejected ~/target_pose: "
          "quaternion (x, y, z, w) is not unit: |q| = 0.9"),
    320: (lambda c: c.twist((0.0, float("inf"), 0.0)), "rejected ~/target_twist: linear[1] is "
          "not finite (inf)"),
    360: (lambda c: c.twist((0.1, 0.0, 0.0), frame="panda_hand_tcp"), "rejected ~/target_twist: "
          "frame_id 'panda_hand_tcp' is not the base frame"),
    800: (lambda c: c.wrench((0.0, NAN, 0.0)), "rejected ~/wrench_reference: force.y is not "
          "finite (nan); keeping f_d = force [0.0, 0.0, -9.0] N"),
    840: (lambda c: c.wrench((0.0, 0.0, 30.0), frame="world"), "rejected ~/wrench_reference: "
          "frame_id 'world' is neither the base frame 'panda_link0' nor the end-effector frame"),
}


def script(client, t_ns):
    if t_ns == 600 * MS:
        client.wrench((0.0, 0.0, -9.0))  # base frame: pushing down, nothing below
    if t_ns % MS == 0 and t_ns // MS in BAD:
        BAD[t_ns // MS][0](client)


def test_bad_targets_rejected_previous_kept(nodes, ros_env):
    run = drive(nodes, ros_env, 2.0, panda=True, script=script,
                before=lambda c: c.pose(TARGET, DOWN))
    for _, line in BAD.values():
        assert line in run.logs, (line, run.logs[-4000:])
    np.testing.assert_allclose(run.x_d[-1], TARGET, rtol=0, atol=1e-9)
    assert np.linalg.norm(run.R_d[-1] - np.diag([1.0, -1.0, -1.0])) < 1e-9
    assert "source: target_twist" not in run.logs  # no bad twist ever drove
    steady = run.e[run.at(1.6):, 2]
    print(f"e_z in free space with f_d = 9 N down: {steady.mean() * 1e3:.4f} mm "
          f"(alpha f_d / K_d = 8 mm)")
    assert np.abs(steady / 0.008 - 1.0).max() < 0.02
