"""~/wrench_reference through the nodes (planar arm, lockstep, the paper's wall at x = 0.65 m,
K_e = 200 kN/m): the target put on the wall's surface, f_d = 20 N along +x (base frame), then a
twist along the wall (0.05 m/s in y): the mean measured force while it moves is 20 +- 0.5 N
(docs/equations.md: f = f_d / (1 + K_d / (alpha K_e)) = 19.89 N on the surface).  Then the
target 5 mm behind the surface: the steady force is f_d + K_d e / alpha within 2 % (e the
published task error)."""

import numpy as np

from drive_harness import drive

WALL, F_D, KD, ALPHA = 0.65, 20.0, 900.0, 0.8
START = (0.55, 0.0)  # the simulator starts 0.1 m from the wall
NS = 1_000_000_000


def script(client, t_ns):
    t = t_ns / NS
    if t_ns == NS:  # at the wall since ~0.7 s: press
        client.wrench((F_D, 0.0, 0.0))
    if 1.5 <= t <= 3.5 and t_ns % 20_000_000 == 0:  # along the wall
        client.twist((0.0, 0.05, 0.0))
    if t_ns == 3_700_000_000:  # at rest again: 5 mm behind the surface
        client.pose((WALL + 0.005, 0.098, 0.0))


def test_presses_with_f_d_on_the_surface_and_behind_it(nodes, ros_env):
    run = drive(nodes, ros_env, 5.0, script=script,
                before=lambda c: c.pose((WALL, 0.0, 0.0)),
                simulator=("-p", f"initial_ee_position:=[{START[0]}, {START[1]}]"))
    assert "~/wrench_reference: f_d = force [20.0, 0.0, 0.0] N" in run.logs
    dy = np.diff(run.x_d[:, 1]) / 4e-3
    moving = np.flatnonzero(np.abs(dy - 0.05) < 1e-9)  # the reference at the twist's speed
    assert run.t[moving[0]] < 1.7 and run.t[moving[-1]] > 3.4, (run.t[moving[0]], run.t[moving[-1]])
    f_moving = run.force[moving, 0]
    surface = np.abs(run.x_d[moving, 0] - WALL).max()
    steady = slice(run.at(4.5), None)
    f = run.force[steady, 0]
    predicted = F_D + KD * run.e[steady, 0] / ALPHA
    print(f"moving along the wall at {run.x_d[moving, 0].mean():.6f} m: mean force "
          f"{f_moving.mean():.4f} N ({f_moving.min():.3f}..{f_moving.max():.3f}); 5 mm behind: "
          f"force {f.mean():.4f} N, f_d + K_d e / alpha {predicted.mean():.4f} N "
          f"(e {run.e[steady, 0].mean() * 1e3:.4f} mm)")
    assert surface < 1e-9  # the target stayed on the surface
    assert abs(f_moving.mean() - F_D) < 0.5
    assert np.abs(f / predicted - 1.0).max() < 0.02
    assert abs(run.x_d[-1, 0] - (WALL + 0.005)) < 1e-9
