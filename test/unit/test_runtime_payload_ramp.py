"""payload_mass / payload_com / payload_inertia changed at runtime (staged, applied together at
the next tick) are ramped in like the gains, over gain_ramp_time of tick time along
3 tau^2 - 2 tau^3 (runtime.gain_staging.ramp_fraction), from the first tick that sees the change:
the last body's mass at tick k is m_old + (m_new - m_old) s(tau), tau = (t_k - t_0) / T; the
planar arm (gravity in its plane) holding still takes the tool's gravity smoothly (no command
step above 0.2 N m for a 2 kg tool over 0.5 s) and settles on the new payload's gravity;
gain_ramp_time 0 puts it on at once; a change during a ramp goes on from where the ramp is; a
restarted tick sequence puts the target on at once."""

import numpy as np
import pinocchio as pin

from runtime_closed_loop import PERIOD_NS, make_runtime, run
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.payload import Payload, with_payload
from ddarm_idic.core.simulation import ArmSimulator

Q0 = np.array([1.4265, -2.199, -1.1685])
NEW = {"payload_mass": 2.0, "payload_com": [0.0, 0.05, 0.0]}


def planar():
    return load_arm_model(None, "ee_link", ["x", "y"], [0.0, -9.81, 0.0])


def smoothstep(tau):
    tau = min(max(tau, 0.0), 1.0)
    return tau * tau * (3.0 - 2.0 * tau)


def test_runtime_payload_change_is_ramped_in_like_the_gains():
    arm = planar()
    runtime = make_runtime(arm, gain_ramp_time=0.5)
    carrier = runtime.payload.carrier
    own = arm.model.inertias[carrier.joint].mass
    masses = []
    runtime_tick = runtime.loop.tick

    def tick(q, dq, f, t_ns, horizon_ns=0):
        out = runtime_tick(q, dq, f, t_ns, horizon_ns)
        masses.append(arm.model.inertias[carrier.joint].mass - own)
        return out

    runtime.loop.tick = tick
    sim = ArmSimulator(planar(), None, Q0, dt=4e-5, payload=Payload(2.0, (0.0, 0.05, 0.0)))
    rec = run(runtime, sim, 3.0, changes={50: NEW})
    masses = np.array(masses)
    assert np.array_equal(masses[:50], np.zeros(50))
    for k in range(50, 250):
        assert abs(masses[k] - 2.0 * smoothstep((k - 50) * PERIOD_NS * 1e-9 / 0.5)) < 1e-12, k
    assert np.abs(np.diff(rec.command[40:], axis=0)).max() < 0.2
    loaded = with_payload(planar(), Payload(2.0, (0.0, 0.05, 0.0)))
    want = pin.computeGeneralizedGravity(loaded.model, loaded.model.createData(), rec.q[-1])
    np.testing.assert_allclose(rec.command[-1], want, atol=0.05)  # holding: gravity + tiny PD
    assert runtime.payload.target == Payload(2.0, (0.0, 0.05, 0.0), (0.0,) * 6)
    assert "applied ['payload_com', 'payload_mass'] (payload ramped over 0.5 s)" in (
        runtime.logger.text())


def test_at_once_during_a_ramp_and_after_a_restart():
    arm = planar()
    runtime = make_runtime(arm, gain_ramp_time=0.0)
    joint = runtime.payload.carrier.joint
    own = arm.model.inertias[joint].mass
    runtime.staging.stage({"payload_mass": 1.0})
    runtime.apply_staged()
    assert arm.model.inertias[joint].mass == own + 1.0  # gain_ramp_time 0: at once
    runtime.staging.stage({"gain_ramp_time": 1.0, "payload_mass": 3.0})
    runtime.apply_staged()
    runtime.payload.apply(500 * PERIOD_NS)
    runtime.payload.apply(625 * PERIOD_NS)  # 0.5 s in: half way
    assert abs(arm.model.inertias[joint].mass - own - 2.0) < 1e-12
    runtime.staging.stage({"payload_mass": 0.0})  # during the ramp: from 2 kg, not from 1 or 3
    runtime.apply_staged()
    runtime.payload.apply(700 * PERIOD_NS)
    assert abs(arm.model.inertias[joint].mass - own - 2.0) < 1e-12
    runtime.payload.apply(825 * PERIOD_NS)
    assert abs(arm.model.inertias[joint].mass - own - 1.0) < 1e-12
    runtime.restart("test")
    assert arm.model.inertias[joint].mass == own
