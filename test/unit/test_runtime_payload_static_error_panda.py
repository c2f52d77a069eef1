"""A tool with a payload (docs/equations.md, "A tool with a payload"): the Panda (pose task) holds
its hand down at rest while the simulated arm carries 1.5 kg (centre of mass 5 cm beyond the
TCP on its axis), its F/T reading carrying the tool's weight.  Declared (payload_mass,
payload_com, payload_inertia, ft_tool_compensation): static error <= 0.1 mm.  Undeclared, with
the sensor zeroed with the tool on (the reading at rest removed as bias): the hand sags by
m g / K_z = 16.35 mm (within 1 %); undeclared and not zeroed, the weight read as a contact force
takes alpha of it back: alpha m g / K_z = 13.08 mm."""

import numpy as np

from robust_cases import TOOL, panda_hand_down_6d_optimum
from runtime_closed_loop import make_runtime, run
from ddarm_idic.core.kinematics import end_effector_position
from ddarm_idic.core.robots import load_named_arm
from ddarm_idic.core.simulation import ArmSimulator

K_Z = 900.0
G = 9.81
ORIENTATION = dict(Bd=[60.0] * 3 + [6.0, 6.0, 0.3], Kd=[K_Z] * 3 + [30.0, 30.0, 10.0])


def held(declared: bool, zeroed: bool = False):
    arm = load_named_arm("panda", "pose")
    q0 = np.array(panda_hand_down_6d_optimum())
    sim = ArmSimulator(load_named_arm("panda", "pose"), None, q0, dt=4e-5, payload=TOOL)
    options = dict(ORIENTATION)
    if declared:
        options.update(payload_mass=TOOL.mass, payload_com=list(TOOL.com),
                       payload_inertia=list(TOOL.inertia), ft_tool_compensation=True)
    if zeroed:
        options["ft_bias"] = [*sim.sensor_force(arm.ee_frame_id), 0.0, 0.0, 0.0]
    runtime = make_runtime(arm, null_basis="weighted", **options)
    start = end_effector_position(arm, q0)
    rec = run(runtime, sim, 3.0, wrench_frame="panda_hand_tcp")
    assert np.abs(rec.x[-1] - rec.x[-26]).max() < 2e-6  # at rest: the last 0.1 s
    return rec.x[-1] - start


def test_declared_payload_holds_within_a_tenth_of_a_millimetre():
    error = held(declared=True)
    assert np.linalg.norm(error) <= 0.1e-3, error
    print(f"declared: static error {np.linalg.norm(error) * 1e3:.3g} mm")


def test_undeclared_payload_sags_by_its_weight_over_the_stiffness():
    sag = -held(declared=False, zeroed=True)[2]
    assert abs(sag - TOOL.mass * G / K_Z) <= 0.01 * TOOL.mass * G / K_Z, sag
    read = -held(declared=False)[2]
    assert abs(read - 0.8 * TOOL.mass * G / K_Z) <= 0.01 * TOOL.mass * G / K_Z, read
    print(f"undeclared: {sag * 1e3:.4f} mm zeroed (m g / K_z = {TOOL.mass * G / K_Z * 1e3:.4f}), "
          f"{read * 1e3:.4f} mm read as a force (alpha m g / K_z = "
          f"{0.8 * TOOL.mass * G / K_Z * 1e3:.4f})")
