"""The comparison's metrics of one run, from the core or from a bag (``compare``, ``analyze
--compare``, ``sweep``): :class:`ComparisonRun`, :func:`comparison_metrics`, the table.

The null velocity error is one common measure for every law (docs/why_idic.md):
||q_h' - q_hd'||_H, the H-norm of the homogeneous joint velocity in the IDIC frame (W = H)
against the manipulability reference (:func:`ddarm_idic.core.laws.null_velocity_error_h`),
in sqrt(J).  Contact is where |f| > ``CONTACT_THRESHOLD_N``; "before contact" the samples
before the first contact, "in contact" those from the first to the last, "after impact"
the first ``IMPACT_WINDOW_S`` of contact.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ddarm_idic.core.laws import null_velocity_error_h


CONTACT_THRESHOLD_N = 1.0  # |f| above which the end-effector touches the wall
IMPACT_WINDOW_S = 0.1  # s after the first contact counted as the impact
# the keys of every controller's row in comparison.json, with the table's headers
METRICS = {
    "pre_contact_max_error_mm": "max task error before contact (mm)",
    "contact_mean_force_N": "mean force in contact (N)",
    "contact_peak_force_N": "peak force (N)",
    "null_velocity_error_contact_median": "null velocity error in contact, median (√J)",
    "null_velocity_error_impact_max":
        f"null velocity error {IMPACT_WINDOW_S:g} s after impact, max (√J)",
    "peak_torque_Nm": "peak torque (N m)",
    "manipulability_min": "min m(q)",
}


@dataclass
class ComparisonRun:
    """What the comparison needs of one run; times in s from the path start."""

    name: str
    t: np.ndarray  # (N,) state samples (control ticks for the core)
    error: np.ndarray  # (N,) |x_d - x| in m
    null_error: np.ndarray  # (N,) ||q_h' - q_hd'||_H, W = H
    manipulability: np.ndarray  # (N,)
    tau_t: np.ndarray  # (K,)
    tau: np.ndarray  # (K, n) applied joint torques
    force_t: np.ndarray  # (M,) every force sample
    force: np.ndarray  # (M,) |f|
    joint_names: list
    own_null_error: np.ndarray | None = None  # (N,) |x_Nd' - x_N'| in the law's own frame (rad/s)
    source: str = ""
    cpu_s: float | None = None  # CPU seconds of the run
    extra: dict = field(default_factory=dict)  # further entries of the row (node runs: bringup's)

    @property
    def in_contact(self) -> np.ndarray:
        """Force samples with |f| > CONTACT_THRESHOLD_N."""
        return self.force > CONTACT_THRESHOLD_N

    @property
    def contact_interval(self) -> tuple | None:
        """(first, last) force sample time in contact, or None."""
        touching = np.flatnonzero(self.in_contact)
        if not touching.size:
            return None
        return float(self.force_t[touching[0]]), float(self.force_t[touching[-1]])


def comparison_metrics(run: ComparisonRun) -> dict:
    """One controller's row of comparison.json (module docstring; None where there is no
    contact)."""
    contact = run.contact_interval
    row = {key: None for key in METRICS}
    row["contact_peak_force_N"] = float(run.force.max()) if run.force.size else None
    row["peak_torque_Nm"] = float(np.abs(run.tau).max()) if run.tau.size else None
    row["manipulability_min"] = float(run.manipulability.min())
    if contact is None:
        row["pre_contact_max_error_mm"] = float(run.error.max()) * 1e3
        row.update(run.extra)
        return row
    start, end = contact
    before = run.t < start
    during = (run.t >= start) & (run.t <= end)
    impact = (run.t >= start) & (run.t <= start + IMPACT_WINDOW_S)
    if before.any():
        row["pre_contact_max_error_mm"] = float(run.error[before].max()) * 1e3
    row["contact_mean_force_N"] = float(run.force[run.in_contact].mean())
    if during.any():
        row["null_velocity_error_contact_median"] = float(np.median(run.null_error[during]))
    if impact.any():
        row["null_velocity_error_impact_max"] = float(run.null_error[impact].max())
    row["first_contact_s"] = start
    row["last_contact_s"] = end
    row["null_velocity_error_pre_contact_max"] = (
        float(run.null_error[before].max()) if before.any() else None)
    if run.own_null_error is not None:
        row["own_frame_null_velocity_error_contact_median_rad_s"] = (
            float(np.median(run.own_null_error[during])) if during.any() else None)
        row["own_frame_null_velocity_error_impact_max_rad_s"] = (
            float(run.own_null_error[impact].max()) if impact.any() else None)
    row.update(run.extra)
    return row


def null_velocity_errors(arm, q: np.ndarray, dq: np.ndarray, kappa: float) -> np.ndarray:
    """||q_h' - q_hd'||_H at every sample (rows of q, q')."""
    from ddarm_idic.core.kinematics import jacobian_partial_derivatives
    from ddarm_idic.core.objectives.manipulability import manipulability_gradient_from
    from ddarm_idic.core.terms import robot_terms

    out = np.empty(len(q))
    for i in range(len(q)):
        terms = robot_terms(arm, q[i], dq[i])
        grad_m = manipulability_gradient_from(terms.J, jacobian_partial_derivatives(arm, q[i]))
        out[i] = null_velocity_error_h(terms.J, terms.H, dq[i], grad_m, kappa)
    return out


def comparison_run_from_scenario(arm, result, name: str, kappa: float) -> ComparisonRun:
    """A :class:`ComparisonRun` of a core :class:`~ddarm_idic.core.scenario.ScenarioResult`."""
    return ComparisonRun(
        name=name, t=result.t, error=result.error,
        null_error=null_velocity_errors(arm, result.q, result.dq, kappa),
        manipulability=result.manipulability, tau_t=result.t, tau=result.tau,
        force_t=result.t_sim, force=np.linalg.norm(result.f_sim, axis=1),
        joint_names=list(arm.joint_names),
        own_null_error=np.linalg.norm(result.dx_N - result.dx_Nd, axis=1),
        source="core",
    )


def comparison_run_from_signals(sig, name: str, source: str = "") -> ComparisonRun:
    """A :class:`ComparisonRun` of a bag's :class:`ddarm_idic.analysis.run_metrics.Signals`.

    The torques are those of the bag (``/joint_states`` efforts, else the commands); a bag
    without torques gives an empty torque series.  A wrench re-published with the same stamp
    (a lockstep simulator repeats a tick whose command is late on the wall clock) is one
    sample: the first of them is kept, as the analysis keeps one joint state per stamp.
    """
    n = len(sig.joint_names)
    if sig.tau is None:
        tau_t, tau = np.zeros(0), np.zeros((0, n))
    else:
        tau_t, tau = sig.tau_t, sig.tau
    force_t, first = np.unique(sig.wrench_t, return_index=True)  # sorted by stamp
    return ComparisonRun(
        name=name, t=sig.t, error=sig.error, null_error=sig.null_error_h,
        manipulability=sig.manipulability, tau_t=tau_t, tau=tau,
        force_t=force_t, force=np.linalg.norm(sig.wrench_base[first], axis=1),
        joint_names=list(sig.joint_names), source=source,
    )


def run_window(run: ComparisonRun, start: float, end: float) -> ComparisonRun:
    """``run`` limited to the path times [start, end): states, torques and forces."""
    def keep(t):
        return (t >= start) & (t < end)

    states, torques, forces = keep(run.t), keep(run.tau_t), keep(run.force_t)
    return replace(
        run, t=run.t[states], error=run.error[states], null_error=run.null_error[states],
        manipulability=run.manipulability[states], tau_t=run.tau_t[torques], tau=run.tau[torques],
        force_t=run.force_t[forces], force=run.force[forces],
        own_null_error=None if run.own_null_error is None else run.own_null_error[states],
    )


def comparison_document(runs) -> dict:
    """The content of comparison.json."""
    return {
        "controllers": {run.name: comparison_metrics(run) for run in runs},
        "definitions": {
            "null_velocity_error": "||q_h' - q_hd'||_H in sqrt(J): q_h' = (I - Jbar J) q' (W = H), "
                                   "q_hd' = kappa (I - Jbar J) H^-1 grad m; see docs/why_idic.md",
            "contact": f"|f| > {CONTACT_THRESHOLD_N:g} N; in contact: first to last contact sample",
            "impact_window_s": IMPACT_WINDOW_S,
            "sources": {run.name: run.source for run in runs},
        },
    }


def _cell(value, key):
    if value is None:
        return "—"
    if key == "pre_contact_max_error_mm":
        return f"{value:.4f}"
    if key.startswith("null_velocity") or key == "manipulability_min":
        return f"{value:.4g}"
    return f"{value:.2f}"


def format_table(document: dict) -> str:
    """The controllers × metrics table of ``document`` in Markdown."""
    rows = document["controllers"]
    lines = ["| controller | " + " | ".join(METRICS.values()) + " |",
             "|---|" + "---|" * len(METRICS)]
    for name, row in rows.items():
        lines.append(f"| `{name}` | " + " | ".join(_cell(row[key], key) for key in METRICS) + " |")
    return "\n".join(lines)
