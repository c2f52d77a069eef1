"""runtime.reference_source: a switch of source (reference -> target pose -> reference) joins
from the current reference state.  At the switch tick the target is exactly what the previous
source gave at that tick (checked against a source that never switched), and over the whole run
x_d, x_d', x_d'' (R_d, omega_d, omega_d' on the Panda) stay consistent tick to tick: the step of
each is its derivative's trapezoid over the tick (a jump in any of them breaks that), and no
acceleration moves faster than a bounded jerk."""

import numpy as np
import pinocchio as pin

from reference_source_cases import (DT, DT_NS, Q_PANDA, Q_PLANAR, circle_reference, make_source,
                                    panda, panda_circle_reference, planar, run)
from target_stream_cases import quaternion

from ddarm_idic.core.kinematics import end_effector_pose

#: The largest jerk any piece may have (m/s^3): the stream's 10, the joins' and the paths' less.
JERK = 60.0


def trapezoid_residuals(refs):
    """max |dx_k+1 - dx_k - dt (ddx_k + ddx_k+1) / 2| and the same for x (position rows)."""
    x = np.array([r.x for r in refs])
    dx = np.array([r.dx for r in refs])
    ddx = np.array([r.ddx for r in refs])
    mp = x.shape[1]
    rx = np.abs(np.diff(x, axis=0) - DT * (dx[1:, :mp] + dx[:-1, :mp]) / 2).max()
    rv = np.abs(np.diff(dx, axis=0) - DT * (ddx[1:] + ddx[:-1]) / 2).max()
    jerk = np.abs(np.diff(ddx, axis=0)).max() / DT
    return rx, rv, jerk


def assert_same(a, b):
    for name in ("x", "dx", "ddx"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-12,
                                   err_msg=name)
    if a.rotation is not None:
        np.testing.assert_allclose(a.rotation, b.rotation, rtol=0, atol=1e-12)


def test_planar_reference_to_pose_to_reference():
    arm = planar()
    path = circle_reference()
    pose = lambda s: s.offer_pose("base_link", (0.45, 0.15, 0.0), (0, 0, 0, 1))  # noqa: E731
    later = circle_reference()  # starts at 2.8 s, at rest before: joined while the pose moves

    def start(s):
        s.set_reference(path, 0)

    events = {0: start, 300: pose, 500: lambda s: s.set_reference(later, 700 * DT_NS)}
    refs, switches = run(make_source(arm), Q_PLANAR, 900, events)
    assert [(k, s.previous, s.source) for k, s in switches.items()] == [
        (300, "reference", "target_pose"), (500, "target_pose", "reference")]
    only_reference, _ = run(make_source(arm), Q_PLANAR, 301, {0: start})
    only_stream, _ = run(make_source(arm), Q_PLANAR, 501, {0: start, 300: pose})
    assert_same(refs[300], only_reference[300])  # the stream starts from the reference state
    assert_same(refs[500], only_stream[500])  # the join starts from the stream's state
    assert np.linalg.norm(refs[300].dx) > 0.15 and np.linalg.norm(refs[500].dx) > 0.05  # moving
    rx, rv, jerk = trapezoid_residuals(refs)
    assert rx < 1e-6 and rv < 1e-3 and jerk < JERK, (rx, rv, jerk)
    # the join has ended: the later circle itself
    np.testing.assert_allclose(refs[-1].x, later.sample(199 * DT)[0], rtol=0, atol=1e-12)


def test_panda_pose_switches_keep_rotation_and_rates_continuous():
    arm = panda()
    p, R = end_effector_pose(arm, Q_PANDA)
    turned = np.asarray(pin.exp3(np.array([0.2, -0.1, 0.25]))) @ R
    target = (p + (0.05, -0.03, 0.02), quaternion(turned))
    pose = lambda s: s.offer_pose("panda_link0", *target)  # noqa: E731
    reference = panda_circle_reference(arm)
    events = {10: pose, 150: lambda s: s.set_reference(reference, 250 * DT_NS)}
    refs, switches = run(make_source(arm), Q_PANDA, 1100, events)
    assert [(k, s.source) for k, s in switches.items()] == [(10, "target_pose"), (150, "reference")]
    only_stream, _ = run(make_source(arm), Q_PANDA, 151, {10: pose})
    assert_same(refs[150], only_stream[150])
    assert np.linalg.norm(refs[150].dx[3:]) > 0.1  # turning at the switch
    rx, rv, jerk = trapezoid_residuals(refs)
    assert rx < 1e-6 and rv < 1e-3 and jerk < JERK, (rx, rv, jerk)
    # R_d: each tick's turn is the mean angular velocity over the tick
    for a, b in zip(refs[:-1], refs[1:]):
        turn = np.asarray(pin.log3(b.rotation @ a.rotation.T))
        assert np.abs(turn - DT * (a.dx[3:] + b.dx[3:]) / 2).max() < 1e-6
    final_p, *_, final_R, _, _ = reference.sample_pose(reference.duration)
    np.testing.assert_allclose(refs[-1].x, final_p, atol=1e-9)
    assert np.linalg.norm(pin.log3(refs[-1].rotation @ final_R.T)) < 1e-9
