"""~/wrench_reference through the nodes, the Panda's pose task (config/panda.yaml; the table, the
simulator's contact plane, raised to z = 0.5 m so the hand reaches it in 0.1 m): the target on
the table's surface, hand down, and f_d = 15 N along the hand's own z axis, given in the
end-effector frame (panda_hand_tcp: down, into the table).  The mean measured force is
15 +- 0.5 N downward (docs/equations.md: 15 / (1 + K_d / (alpha K_e)) = 14.92 N), with no
sideways force."""

import numpy as np

from drive_harness import drive

TABLE_Z, F_D = 0.5, 15.0
DOWN = (1.0, 0.0, 0.0, 0.0)  # x, y, z, w: pi about x, the hand's z axis pointing down


def script(client, t_ns):
    if t_ns == 800_000_000:  # on the table since ~0.7 s: press
        client.wrench((0.0, 0.0, F_D), frame="panda_hand_tcp")


def test_presses_on_the_table_with_f_d(nodes, ros_env):
    run = drive(nodes, ros_env, 2.0, panda=True, script=script,
                before=lambda c: c.pose((0.45, 0.0, TABLE_Z), DOWN),
                simulator=("-p", f"wall_point:=[0.45, 0.0, {TABLE_Z}]"))
    assert "f_d = force [0.0, 0.0, 15.0] N, torque [0.0, 0.0, 0.0] N m in 'panda_hand_tcp'" \
        in run.logs
    steady = slice(run.at(1.5), None)
    f = run.force[steady]
    print(f"mean force on the table {f.mean(axis=0).round(4).tolist()} N "
          f"(z {f[:, 2].min():.3f}..{f[:, 2].max():.3f})")
    assert abs(-f[:, 2].mean() - F_D) < 0.5
    assert np.abs(f[:, :2]).max() < 1e-9
    assert np.abs(run.x_d[steady, 2] - TABLE_Z).max() < 1e-9  # the target on the surface
