"""The paper's closed-loop scenario (section 5) with the ROS-free runner: the claims of Fig. 3.

Two runs, each once per module (both integrate at 25 kHz):
* ``paper_run``: the paper's setting, 250 Hz control, 6 s;
* ``fine_run``: the same scenario with a 10x faster controller (2500 Hz, 10
  substeps), up to 3.1 s (past the impact and the deepest point of the path).
  What shrinks ~10x from the paper run to the fine run is discretisation of the
  controller (zero-order hold of the torque); what does not shrink is physics.

Claims checked:
1. before the first contact the Cartesian tracking error stays below 0.1 mm;
2. the impedance relation Lambda e'' + B_d e' + K_d e = alpha f holds along the run
   up to the zero-order-hold error: e'' is the true acceleration of the
   simulated arm (forward dynamics with the held torque and the contact force)
   at the end of every hold period, where the hold error is largest;
3. the null velocity tracks x_Nd', and the impact does not enter the null dynamics;
4. in contact, at the deepest point of the path (t = 3 s), f ~ K_d 0.05 / alpha = 56 N.
"""

import numpy as np
import pytest

from ddarm_idic.core.decomposition import decompose
from ddarm_idic.core.dynamics import forward_dynamics, mass_matrix
from ddarm_idic.core.kinematics import jacobian, task_drift
from ddarm_idic.core.model import load_arm_model
from ddarm_idic.core.scenario import ScenarioConfig, run_scenario
from ddarm_idic.core.terms import robot_terms

ARM = load_arm_model()
PAPER = ScenarioConfig()
FINE = ScenarioConfig(duration=3.1, control_rate=2500.0, substeps=10)
IMPACT_WINDOW = 0.15  # s after first contact; the contact mode decays with 2 Lambda / B_d ~ 0.1 s


@pytest.fixture(scope="module")
def paper_run():
    return run_scenario(ARM, PAPER)


@pytest.fixture(scope="module")
def fine_run():
    return run_scenario(ARM, FINE)


def path_crossing_time(position=0.65):
    """When x_d first reaches the wall plane (bisection on the reference itself)."""
    lo, hi = 0.0, 3.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if PAPER.path.sample(mid)[0][0] < position else (lo, mid)
    return hi


def hold_end_residuals(result, config):
    """Residual of the impedance relation at the end of each hold, t_{k+1}^-.

    State (q, q') and force f at tick k+1, torque tau_k still applied:
    r = Lambda (x_d'' - x'') + B_d e' + K_d e - alpha f, x'' = J H^-1 (tau_k - n - J^T f) + h.
    Also returns the sizes of the terms and the prediction J_H^+T (tau_{k+1} - tau_k):
    the residual the next torque update removes.
    """
    gains = config.gains
    rows = []
    for k in range(len(result.t) - 1):
        q, dq, f = result.q[k + 1], result.dq[k + 1], result.f[k + 1]
        x_d, dx_d, ddx_d = config.path.sample(result.t[k + 1])
        J, H = jacobian(ARM, q), mass_matrix(ARM, q)
        ddq = forward_dynamics(ARM, q, dq, result.tau[k] - J.T @ f)
        ddx = J @ ddq + task_drift(ARM, q, dq)
        Lambda = np.linalg.inv(J @ np.linalg.solve(H, J.T))
        inertial = Lambda @ (ddx_d - ddx)
        damping = gains.Bd @ (dx_d - result.dx[k + 1])
        stiffness = gains.Kd @ (x_d - result.x[k + 1])
        force = gains.alpha * f
        residual = inertial + damping + stiffness - force
        predicted = Lambda @ J @ np.linalg.solve(H, result.tau[k + 1] - result.tau[k])
        rows.append((residual, predicted, inertial, damping, stiffness, force, Lambda @ ddx_d))
    names = ("residual", "predicted", "inertial", "damping", "stiffness", "force", "feedforward")
    arrays = {name: np.array([row[i] for row in rows]) for i, name in enumerate(names)}
    arrays["t"] = result.t[1:]
    arrays["in_contact"] = np.linalg.norm(result.f[1:], axis=1) > 0.0
    return arrays


@pytest.fixture(scope="module")
def residuals(paper_run, fine_run):
    return hold_end_residuals(paper_run, PAPER), hold_end_residuals(fine_run, FINE)


def peak(values, mask):
    return float(np.linalg.norm(values[mask], axis=1).max())


def test_tracking_error_below_0_1_mm_before_first_contact(paper_run):
    t_contact = paper_run.first_contact_time()
    # the end-effector meets the wall when the reference does (within two control periods)
    assert abs(t_contact - path_crossing_time()) < 2 * PAPER.control_period
    before = paper_run.t < t_contact
    assert before.sum() > 600
    assert paper_run.error[before].max() < 1e-4, f"{paper_run.error[before].max() * 1e3:.4f} mm"
    assert paper_run.max_free_motion_error() < 1e-4
    # torques stay inside the limits, so the controller's law is applied unclipped
    assert np.all(np.abs(paper_run.tau) < ARM.effort_limits)


def test_impedance_relation_holds_up_to_zero_order_hold_error(paper_run, fine_run, residuals):
    paper, fine = residuals
    # the whole residual is what the next torque update removes: r(t_{k+1}^-) = J_H^+T (tau_{k+1} - tau_k)
    for res in (paper, fine):
        scale = np.abs(res["residual"]).max()
        np.testing.assert_allclose(res["residual"], res["predicted"], rtol=0, atol=1e-8 * scale)

    def windows(res, result):
        t_contact = result.first_contact_time()
        free = res["t"] < t_contact
        settled = res["in_contact"] & (res["t"] >= t_contact + IMPACT_WINDOW) & (res["t"] < FINE.duration)
        impact = res["in_contact"] & (res["t"] < t_contact + IMPACT_WINDOW)
        return free, settled, impact

    pf, ps, pi = windows(paper, paper_run)
    ff, fs, fi = windows(fine, fine_run)
    assert ps.sum() > 20 and pi.sum() > 20

    # at the paper's 250 Hz: small against the terms it balances
    # free motion: residual ~ T |d/dt (Lambda x_d'')| -> well under 1 % of the feed-forward force
    free_ratio = peak(paper["residual"], pf) / peak(paper["feedforward"], pf)
    assert free_ratio < 0.01, f"free-motion residual / Lambda x_d'' = {free_ratio:.4f}"
    # settled contact: under 5 % of alpha f
    contact_ratio = peak(paper["residual"], ps) / peak(paper["force"], ps)
    assert contact_ratio < 0.05, f"settled-contact residual / alpha f = {contact_ratio:.4f}"

    # first order in the control period: 10x faster control, ~10x smaller residual
    assert peak(fine["residual"], ff) / peak(paper["residual"], pf) < 0.2
    assert peak(fine["residual"], fs) / peak(paper["residual"], ps) < 0.2
    # at the impact the contact mode (omega ~ 260 rad/s, omega T ~ 1 at 250 Hz) is not yet
    # resolved, so the shrinking is slower than first order, but it does shrink
    assert peak(fine["residual"], fi) / peak(paper["residual"], pi) < 0.3


def null_velocity_error(result):
    return np.abs(result.dx_Nd - result.dx_N).max(axis=1)


def test_null_velocity_tracks_its_reference(paper_run):
    t_contact = paper_run.first_contact_time()
    before = paper_run.t < t_contact
    reference_peak = np.abs(paper_run.dx_Nd[before]).max()
    assert reference_peak > 1.0  # rad/s: the secondary task really moves the arm
    error = null_velocity_error(paper_run)[before]
    assert error.max() < 1e-3 * reference_peak, f"{error.max():.2e} rad/s vs reference {reference_peak:.2f}"
    # after leaving the wall and settling, tracking is as good again
    leave = paper_run.t[np.flatnonzero(paper_run.contact_mask())[-1]]
    after = paper_run.t > leave + 1.0
    assert null_velocity_error(paper_run)[after].max() < 1e-3 * np.abs(paper_run.dx_Nd[after]).max()


def impact_peaks(result):
    """Peaks over the 0.1 s after first contact: |e_N'|, |e'| and the swing of x_Nd'."""
    t_contact = result.first_contact_time()
    window = (result.t >= t_contact) & (result.t < t_contact + 0.1)
    task = np.linalg.norm(result.dx_d - result.dx, axis=1)[window].max()
    return null_velocity_error(result)[window].max(), task, np.ptp(result.dx_Nd[window])


def test_impact_does_not_enter_the_null_dynamics(paper_run, fine_run):
    # (a) along the run, at every tick in contact: the contact force changes x'' by -Lambda^-1 f
    #     but x_N'' by J_N H^-1 J^T f = 0 (W = H), i.e. not at all
    contact = np.flatnonzero(paper_run.contact_mask())
    assert contact.size > 50
    for k in contact:
        q, dq, f = paper_run.q[k], paper_run.dq[k], paper_run.f[k]
        terms = robot_terms(ARM, q, dq)
        ets = decompose(terms, terms.H, terms.dH)
        push = np.linalg.solve(terms.H, terms.J.T @ f)  # change of q'' caused by f
        assert np.abs(ets.J_N @ push).max() < 1e-10 * np.abs(terms.J @ push).max()

    # (b) what the sampled controller shows at the impact: the null velocity error there is a
    #     sampling error of the fast-moving reference x_Nd'(q) (q' jumps), it shrinks with the
    #     control period; the task velocity error at the impact is physical and does not
    null_paper, task_paper, swing_paper = impact_peaks(paper_run)
    null_fine, task_fine, swing_fine = impact_peaks(fine_run)
    assert swing_paper > 1.0 and swing_fine > 1.0  # the reference swings by > 1 rad/s in 0.1 s
    assert task_paper > 0.2  # m/s: the wall stops the end-effector
    assert null_fine / null_paper < 0.2, f"null error at impact {null_paper:.3g} -> {null_fine:.3g} rad/s"
    assert 0.8 < task_fine / task_paper < 1.25, f"task error at impact {task_paper:.3g} -> {task_fine:.3g} m/s"
    # with the fine controller the null error at the impact is a few percent of the reference swing
    assert null_fine < 0.05 * swing_fine


def test_contact_force_at_the_deepest_point_is_about_56_newton(paper_run):
    gains, wall = PAPER.gains, PAPER.wall
    nominal = gains.Kd[0, 0] * 0.05 / gains.alpha  # 56.25 N: the reference is 5 cm behind the wall
    k = int(round(3.0 / PAPER.control_period))
    assert paper_run.t[k] == pytest.approx(3.0)
    f = paper_run.f[k]
    assert abs(f[1]) == 0.0 and f[0] > 0.0  # frictionless wall: normal force only
    assert abs(f[0] - nominal) < 0.1 * nominal, f"f(3 s) = {f[0]:.2f} N"
    # refined quasi-static estimate: end-effector resting on the wall (x = 0.65 + f/K_e,
    # x' = x'' = 0 along the normal) while x_d'' = (-R theta'^2, 0) at the deepest point:
    # alpha f = K_d (0.05 - f / K_e) + (Lambda x_d'')_x
    _, _, ddx_d = PAPER.path.sample(3.0)
    J, H = jacobian(ARM, paper_run.q[k]), mass_matrix(ARM, paper_run.q[k])
    Lambda = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    K = gains.Kd[0, 0]
    estimate = (K * 0.05 + (Lambda @ ddx_d)[0]) / (gains.alpha + K / wall.stiffness)
    assert abs(f[0] - estimate) < 0.05 * estimate, f"f(3 s) = {f[0]:.2f} N, estimate {estimate:.2f} N"
