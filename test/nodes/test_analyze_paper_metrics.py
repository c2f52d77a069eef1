"""`analyze` on a bag of the paper scenario gives Fig. 3 and metrics that match independent checks.

The bag comes from the ROS-free core run (ddarm_idic.bag.core_bag) written the way the
nodes publish.  Expected values are derived here without the analysis code: the planar
3-link kinematics in closed form, the joint efforts and wrenches read straight from the
bag, the path's wall crossing from the reference alone.
"""

import dataclasses
import json
import subprocess

import matplotlib.image as mpimg
import numpy as np
import pytest
from conftest import executable
from core_cases import closed_form_tip_jacobian
from rosbags.highlevel import AnyReader

from ddarm_idic.core.trajectory import CirclePath
from ddarm_idic.bag.core_bag import core_bags

WALL = 0.65


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    bag = core_bags(tmp_path_factory.getbasetemp() / "shared")["mcap"]
    out = tmp_path_factory.mktemp("analysis")
    analyze = executable("analyze")  # the console script (venv or colcon install)
    run = subprocess.run([str(analyze), str(bag), "--out", str(out)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return bag, out, json.loads((out / "metrics.json").read_text()), run


@pytest.fixture(scope="module")
def bag_states(analysed):
    bag = analysed[0]
    q, effort, force = [], [], []
    with AnyReader([bag]) as reader:
        for conn, _, raw in reader.messages():
            if conn.topic == "/joint_states":
                msg = reader.deserialize(raw, conn.msgtype)
                q.append(msg.position)
                effort.append(msg.effort)
            elif conn.topic == "/ft_sensor/wrench":
                f = reader.deserialize(raw, conn.msgtype).wrench.force
                force.append((f.x, f.y, f.z))
    return np.array(q), np.array(effort), np.array(force)


def test_tracking_error_before_contact_is_below_0_1_mm(analysed):
    before = analysed[2]["tracking_error_m"]["before_contact"]
    assert before["samples"] > 2000
    assert before["max"] < 1e-4 and before["rms"] <= before["max"]


def test_contact_starts_when_the_path_crosses_the_wall(analysed):
    path = CirclePath()
    lo, hi = 0.0, 3.0  # x_d rises monotonically to 0.70 m at t = 3 s: bisect x_d = 0.65
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if path.sample(mid)[0][0] < WALL else (lo, mid)
    metrics = analysed[2]
    assert abs(metrics["first_contact_time_s"] - lo) < 5e-3
    assert metrics["tracking_error_m"]["during_contact"]["max"] > 0.04  # held 5 cm off x_d
    assert metrics["tracking_error_m"]["after_contact"]["max"] < metrics[
        "tracking_error_m"]["during_contact"]["max"]


def test_contact_forces(analysed, bag_states):
    force = analysed[2]["contact_force"]
    magnitudes = np.linalg.norm(bag_states[2], axis=1)
    # the peak over every 25 kHz sample (frame-invariant magnitude read from the bag)
    assert force["peak_magnitude_N"] == pytest.approx(magnitudes.max(), rel=1e-12)
    assert force["peak_normal_N"] == pytest.approx(magnitudes.max(), rel=1e-3)  # frictionless wall
    assert 40.0 < force["at_deepest_reference_N"] < 65.0
    assert force["deepest_reference_time_s"] == pytest.approx(3.0, abs=1e-3)
    assert 45.0 < force["peak_normal_after_impact_N"] < 65.0
    assert force["peak_normal_N"] > force["peak_normal_after_impact_N"]  # the impact spike
    assert 0.0 < force["mean_normal_in_contact_N"] < force["peak_normal_after_impact_N"]


def test_manipulability_range_and_torque_peaks(analysed, bag_states):
    q, effort, _ = bag_states
    metrics = analysed[2]
    m = [np.sqrt(np.linalg.det(J @ J.T)) for J in map(closed_form_tip_jacobian, q[::25])]
    assert metrics["manipulability_range"] == pytest.approx([min(m), max(m)], abs=1e-9)
    peaks = metrics["torque"]["peak_abs_Nm"]
    assert list(peaks) == ["joint1", "joint2", "joint3"]
    np.testing.assert_allclose(list(peaks.values()), np.abs(effort).max(axis=0), rtol=1e-12)


def test_null_motion_is_tracked_and_agrees_with_the_controller(analysed):
    metrics = analysed[2]
    null = metrics["null_velocity_error"]
    assert null["rms"] < 0.05 and null["max"] < 1.0  # largest at the impact
    consistency = metrics["controller_consistency"]
    assert consistency["ticks_compared"] == 1500
    for key in ("task_error_max_diff_m", "null_velocity_max_diff",
                "null_velocity_reference_max_diff", "manipulability_max_diff"):
        assert consistency[key] < 1e-9, key


def test_run_figures_and_counts(analysed):
    bag, out, metrics, run = analysed
    assert metrics["sim_duration_s"] == pytest.approx(6.0)
    assert metrics["message_counts"]["/joint_states"] == 150001
    assert metrics["message_counts"]["/ft_sensor/wrench"] == 150001
    assert metrics["analysis"]["states_analysed"] == 6001  # 1 kHz of the 25 kHz states
    assert "100.0%" in run.stderr  # the progress bar
    assert "tracking error before contact" in run.stdout and "fig3.png" in run.stdout
    names = ["fig3.png"] + [f"fig3{k}_{n}.png" for k, n in zip(
        "abcdef", ["position", "velocity", "null_velocity", "manipulability", "torque",
                   "contact_force"])]
    # the same figures with every data series NaN (axes, labels, legend, contact shading only):
    # a figure whose lines are missing has no more ink than these
    blank = figures_without_data(bag, out.parent / "blank")
    for name in names:
        image = mpimg.imread(out / name)
        assert image.shape[0] > 300 and image.shape[1] > 600, name
        extra = ink(image) - ink(mpimg.imread(blank / name))
        assert extra > 0.005, f"{name}: {extra:.4f} of the pixels more ink than without its data"


def ink(image) -> float:
    return float((image[..., :3].mean(axis=2) < 0.9).mean())


def figures_without_data(bag, out):
    """Fig. 3 drawn by the analysis's own figure code from the bag's signals with every plotted
    series replaced by NaN (the time axes kept)."""
    from ddarm_idic.analysis.figures import write_figures
    from ddarm_idic.analysis.run_metrics import recompute
    from ddarm_idic.bag.reading import read_run
    from ddarm_idic.core.model import load_arm_model

    arm = load_arm_model()
    sig = recompute(read_run(bag, arm.joint_names, progress=False), arm)
    nan = {name: np.full_like(getattr(sig, name), np.nan) for name in (
        "x", "dx", "x_d", "dx_d", "dx_N", "dx_Nd", "manipulability", "tau", "f", "wrench_base")}
    out.mkdir()
    write_figures(dataclasses.replace(sig, **nan), out)
    return out
