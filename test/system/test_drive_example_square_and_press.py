"""examples/drive_square.py, the README's "Driving the arm" client, against the simulator and the
controller in lockstep (planar arm, its wall moved to x = 0.45 m to shorten the run): it sends its
whole script and exits 0; the reference the controller tracked passes exactly through the four
corners of the square in order (each a target at rest), the arm presses on the wall with the f_d
it sent (20 N: 20 +- 0.5 N measured), lets go (f -> 0) and is back at the first corner."""

import subprocess
import sys

import numpy as np

from conftest import REPO
from drive_harness import drive

CORNER, SIDE, DWELL, PRESS_FOR = (0.2, 0.0), 0.1, 0.8, 0.8  # the square starts at the arm
WALL, FORCE = 0.45, 20.0


def test_example_draws_the_square_and_presses(nodes, ros_env, tmp_path):
    log_path = tmp_path / "drive_square.log"
    procs = []

    def start(client):
        with open(log_path, "w") as log:
            procs.append(subprocess.Popen(
                [sys.executable, str(REPO / "examples" / "drive_square.py"),
                 "--corner", str(CORNER[0]), str(CORNER[1]), "0.0", "--side", str(SIDE),
                 "--dwell", str(DWELL), "--press-at", str(WALL), "0.0", "0.0",
                 "--press-for", str(PRESS_FOR), "--ramp", "0.2"],
                env=ros_env, stdout=log, stderr=subprocess.STDOUT))

    try:
        # 5 corners, 2 dwells onto the wall, the press, a ramp and a dwell, 2 dwells back: 9 s
        run = drive(nodes, ros_env, 9.4, before=start, wait_log=None,
                    simulator=("-p", f"wall_position:={WALL}"))
        assert procs[0].wait(timeout=60) == 0, log_path.read_text()
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    corners = [np.array(CORNER) + d for d in ((0, 0), (SIDE, 0), (SIDE, SIDE), (0, SIDE))]
    reached = [int(np.argmin(np.linalg.norm(run.x_d - c, axis=1))) for c in corners[1:]]
    for k, c in zip(reached, corners[1:]):
        np.testing.assert_allclose(run.x_d[k], c, rtol=0, atol=1e-9)
    assert reached == sorted(reached), reached
    pressing = np.flatnonzero(run.force[:, 0] > 1.0)
    assert len(pressing) > 0.8 * PRESS_FOR / 0.004, len(pressing)
    late = pressing[len(pressing) // 3: 2 * len(pressing) // 3]  # between the ramps
    print(f"corners reached at {run.t[reached].round(3).tolist()} s; pressing "
          f"{run.t[pressing[0]]:.3f}..{run.t[pressing[-1]]:.3f} s, mean force of its middle third "
          f"{run.force[late, 0].mean():.4f} N")
    assert np.abs(run.x_d[late, 0] - WALL).max() < 1e-9
    assert abs(run.force[late, 0].mean() - FORCE) < 0.5
    assert run.force[-1, 0] == 0.0  # let go: off the wall
    np.testing.assert_allclose(run.x_d[-1], corners[0], rtol=0, atol=1e-9)  # back
