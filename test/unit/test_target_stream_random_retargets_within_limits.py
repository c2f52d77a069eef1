"""TargetStream under random sequences of up to 7 targets (poses, and poses mixed with
twists) on the planar, position and pose tasks: every plan is made (no ruckig refusal), every
sequence ends held, and the sampled norms stay within the limits: to 1e-6 for pose targets
(the rotation's jerk, by differences of omega' = J_l phi'' + J_l' phi', within 5 %); with twists,
whose speed ruckig's velocity interface does not bound, within 3 % (docs/equations.md)."""

import numpy as np
from target_stream_cases import LIMITS, at_rest, peaks, quaternion, rotation_about, run

from ddarm_idic.runtime.target_stream import TargetStream

TASKS = (["x", "y"], "position", "pose")


def worst_ratios(seed, twist_share, trials=45):
    """Largest peak / limit over the trials: (v, a, j) of translation, then of rotation."""
    rng = np.random.default_rng(seed)
    worst = np.zeros(6)
    for trial in range(trials):
        axes = TASKS[trial % 3]
        stream = TargetStream(axes, LIMITS)
        n = 2 if trial % 3 == 0 else 3
        stream.reset(0, at_rest(rng.normal(size=n) * 0.2,
                                rotation=np.eye(3) if axes == "pose" else None))
        events = {}
        for k in sorted(set(rng.integers(0, 400, size=rng.integers(1, 8)).tolist())):
            p = rng.normal(size=3) * 0.3
            if rng.random() < twist_share:
                w = rng.normal(size=3)
                events[k] = lambda s, t, p=p, w=w: s.set_twist(t, p, w)
            else:
                q = quaternion(rotation_about(rng.normal(size=3), rng.uniform(0.0, 3.1)))
                events[k] = lambda s, t, p=p, q=q: s.set_pose(t, p, q)
        s = run(stream, 1500, events)
        assert stream.last_error is None and stream.mode == "held", (trial, stream.mode)
        groups = [(slice(0, n), 0)] + ([(slice(3, 6), 1)] if axes == "pose" else [])
        for rows, g in groups:
            limits = (LIMITS.velocity[g], LIMITS.acceleration[g], LIMITS.jerk[g])
            ratio = np.array(peaks(s, rows)) / limits
            worst[3 * g:3 * g + 3] = np.maximum(worst[3 * g:3 * g + 3], ratio)
    return worst


def test_pose_targets_keep_every_norm():
    worst = worst_ratios(1, twist_share=0.0)
    assert np.all(worst[:5] <= 1 + 1e-6), worst
    assert worst[5] <= 1.05, worst
    assert worst[0] > 0.99  # the sequences do go at full speed


def test_pose_and_twist_targets_keep_the_norms_within_3_percent():
    worst = worst_ratios(2, twist_share=0.3)
    assert np.all(worst <= 1.03), worst
    assert worst[1] <= 1 + 1e-6 and worst[4] <= 1 + 1e-6, worst  # accelerations: exactly
