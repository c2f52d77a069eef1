"""The simulator's fast semi-implicit Euler step against a Wall (or no contact) gives bit for bit
the general step's state, force and time, in free motion, in contact and across the wall."""

import numpy as np
import pytest

from ddarm_idic.core.contact import Wall
from ddarm_idic.core.initial import initial_configuration
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.simulation import ArmSimulator

ARM = load_arm_model()
Q0 = initial_configuration(ARM, x0=np.array([0.63, 0.0]))  # 2 cm before the wall at x = 0.65


def pair(wall):
    fast = ArmSimulator(ARM, wall, Q0)
    general = ArmSimulator(ARM, wall, Q0)
    general._fast = False  # the general path of step()
    return fast, general


def assert_same(a, b):
    for name in ("q", "dq", "p", "x", "force", "_f_contact"):
        va, vb = getattr(a, name), getattr(b, name)
        assert va.shape == vb.shape and va.tobytes() == vb.tobytes(), name
    assert a.t == b.t and a.step_count == b.step_count


@pytest.mark.parametrize("wall", [Wall(), Wall(position=0.62, normal=(0.6, 0.8)),
                                  Wall(position=-0.55, normal=(-1.0, 0.0)), None],
                         ids=["paper", "oblique", "negative_normal", "none"])
def test_fast_step_is_the_general_step(wall):
    fast, general = pair(wall)
    assert fast._fast
    rng = np.random.default_rng(3)
    contact_steps = 0
    for tick in range(40):  # 40 ticks of 100 steps, torques pushing into and out of the wall
        tau = rng.normal(scale=15.0, size=3) + np.array([20.0, 8.0, 2.0]) * (1 if tick < 25 else -1)
        fast.set_torque(tau)
        general.set_torque(tau)
        for _ in range(100):
            fast.step()
            general.step()
            assert_same(fast, general)
            contact_steps += bool(fast.force.any())
    if wall is not None and wall.normal == (1.0, 0.0):
        assert 0 < contact_steps < 4000  # both free motion and contact were exercised


def test_replacing_the_wall_keeps_both_paths_equal():
    fast, general = pair(Wall())
    for wall in (Wall(position=0.5, stiffness=1e5), None, Wall(position=0.61)):
        fast.wall = general.wall = wall
        general._fast = False
        fast.set_torque(np.array([30.0, 10.0, 3.0]))
        general.set_torque(np.array([30.0, 10.0, 3.0]))
        for _ in range(300):
            fast.step()
            general.step()
            assert_same(fast, general)


def test_rk4_and_other_contacts_use_the_general_path():
    from ddarm_idic.core.contact import ContactPlane

    assert not ArmSimulator(ARM, Wall(), Q0, integrator="rk4")._fast
    assert not ArmSimulator(ARM, ContactPlane(), Q0)._fast
