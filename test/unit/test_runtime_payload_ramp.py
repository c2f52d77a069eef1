"""payload_mass / payload_com / payload_inertia changed at runtime (staged, applied together at
the next tick) are blended into the model over payload_ramp_time of tick time, C2: the last
body's mass at tick k is m_old + (m_new - m_old) rho(u), rho = 10u^3 - 15u^4 + 6u^5,
u = (t_k - t_0) / T from the first tick after the change; the planar arm (gravity in its plane)
holding still gets the hold torque's gravity part smoothly (no command step above 0.2 N m for a
2 kg tool over 0.5 s) and settles on the new payload's gravity; payload_ramp_time 0 puts it
on at once; a time that goes back (a restarted driver) restarts the blend instead of jumping."""

import numpy as np
import pinocchio as pin

from robust_cases import quintic
from runtime_closed_loop import PERIOD_NS, make_runtime, run
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.payload import Payload, with_payload
from ddarm_idic.core.simulation import ArmSimulator

Q0 = np.array([1.4265, -2.199, -1.1685])
NEW = {"payload_mass": 2.0, "payload_com": [0.0, 0.05, 0.0]}


def planar():
    return load_arm_model(None, "ee_link", ["x", "y"], [0.0, -9.81, 0.0])


def test_runtime_payload_change_is_ramped_in():
    arm = planar()
    runtime = make_runtime(arm, payload_ramp_time=0.5)
    carrier = runtime.payload.carrier
    own = arm.model.inertias[carrier.joint].mass
    masses = []
    runtime_tick = runtime.loop.tick

    def tick(q, dq, f, t_ns, horizon_ns=0):
        out = runtime_tick(q, dq, f, t_ns, horizon_ns)
        masses.append(arm.model.inertias[carrier.joint].mass - own)
        return out

    runtime.loop.tick = tick
    plant = planar()
    sim = ArmSimulator(plant, None, Q0, dt=4e-5, payload=Payload(2.0, (0.0, 0.05, 0.0)))
    rec = run(runtime, sim, 3.0, changes={50: NEW})
    masses = np.array(masses)
    assert np.array_equal(masses[:50], np.zeros(50))
    for k in range(50, 250):
        u = min((k - 50) * PERIOD_NS * 1e-9 / 0.5, 1.0)
        assert abs(masses[k] - 2.0 * quintic(u)[0]) < 1e-12, k
    assert np.abs(np.diff(rec.command[40:], axis=0)).max() < 0.2
    loaded = with_payload(planar(), Payload(2.0, (0.0, 0.05, 0.0)))
    want = pin.computeGeneralizedGravity(loaded.model, loaded.model.createData(), rec.q[-1])
    np.testing.assert_allclose(rec.command[-1], want, atol=0.05)  # holding: gravity + tiny PD
    assert runtime.payload.target == Payload(2.0, (0.0, 0.05, 0.0), (0.0,) * 6)
    assert "applied ['payload_com', 'payload_mass']" in runtime.logger.text()


def test_ramp_time_zero_at_once_and_time_going_back_restarts_the_blend():
    arm = planar()
    runtime = make_runtime(arm, payload_ramp_time=0.0)
    joint = runtime.payload.carrier.joint
    own = arm.model.inertias[joint].mass
    runtime.staging.stage({"payload_mass": 1.0})
    runtime.apply_staged()
    runtime.payload.apply(10 * PERIOD_NS)
    assert arm.model.inertias[joint].mass == own + 1.0
    runtime.payload.ramp_time = 1.0
    runtime.payload.change(Payload(3.0))
    runtime.payload.apply(500 * PERIOD_NS)
    runtime.payload.apply(625 * PERIOD_NS)  # 0.5 s in: half way
    assert abs(arm.model.inertias[joint].mass - own - 2.0) < 1e-12
    runtime.payload.apply(0)  # the time went back: the blend starts there, from where it was
    assert abs(arm.model.inertias[joint].mass - own - 2.0) < 1e-12
    runtime.payload.apply(250 * PERIOD_NS)
    assert arm.model.inertias[joint].mass == own + 3.0
