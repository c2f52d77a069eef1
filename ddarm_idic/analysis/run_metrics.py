"""The paper's Fig. 3 quantities and the run's metrics, recomputed from a bag (ROS-free).

From the decimated ``/joint_states`` (q, q') and the URDF, through the core:

* x = k(q), x' = J q' (eq. 1) from :func:`ddarm_idic.core.terms.robot_terms`;
* x_N' = J_N q' (eq. 10) with J_N = (V^T W V)^-1 V^T W, W = H for IDIC, and V the null
  basis transported from sample to sample (:func:`~ddarm_idic.core.decomposition.null_space_basis`
  with the previous V, starting like the controller from no previous basis);
* x_Nd' = kappa Lambda_N^-1 V^T grad p (section 5; kappa from ``--kappa``, the bag does
  not carry it; p the objective, manipulability unless told, V normalised as the
  controller's ``null_basis``) and m(q) = sqrt(det(J J^T));
* any task: x, x_d are the position rows; x', x_d' all m rows (the angular velocity on the
  orientation rows); with orientation rows also |log(R_d R^T)| (R_d of the reference,
  interpolated as the controller does, :class:`ddarm_idic.runtime.pose_reference.SampledRotation`);
* the comparison's common null-velocity error ||q_h' - q_hd'||_H (W = H whatever
  ``weighting``; :func:`ddarm_idic.core.laws.null_velocity_error_h`);
* the desired x_d, x_d' from ``/idic/reference`` (header.stamp = path start, points at
  time_from_start), interpolated with :class:`ddarm_idic.core.reference.SampledReference`
  (quintic Hermite) when present, else linearly; the reference in force at a sample is
  the last one received before it;
* the wrench rotated from its ``frame_id`` into the base frame with the rotation of that
  frame at the nearest analysed state (:func:`~ddarm_idic.core.kinematics.force_in_task_axes`
  at the analysed states; all samples for the force peak).

Contact is where |f| exceeds ``contact_threshold``; "before", "during" and "after"
contact are the samples before the first, between the first and last, and after the last
contact sample; the force peak "after impact" leaves out the first ``IMPACT_WINDOW_S``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ddarm_idic.core.decomposition import (
    BASES,
    null_inertia,
    null_space_basis,
    null_space_jacobian,
    task_inertia,
)
from ddarm_idic.core.kinematics import (
    force_in_task_axes,
    frame_rotation,
    jacobian_partial_derivatives,
)
from ddarm_idic.core.laws import null_velocity_error_h
from ddarm_idic.core.objectives.manipulability import manipulability, manipulability_gradient_from
from ddarm_idic.core.null_reference import null_velocity_reference_from
from ddarm_idic.core.model import AXIS_INDEX, ArmModel, ModelError
from ddarm_idic.core.objectives import OBJECTIVES, objective_gradient
from ddarm_idic.core.task import orientation_error
from ddarm_idic.core.terms import robot_terms
from ddarm_idic.runtime.pose_reference import SampledRotation
from ddarm_idic.bag.reading import (
    COMMANDS,
    JOINT_STATES,
    MANIPULABILITY,
    NULL_VELOCITY,
    NULL_VELOCITY_REFERENCE,
    REFERENCE,
    TASK_ERROR,
    WRENCH,
    BagReadError,
    Reference,
    RunData,
)

try:  # quintic Hermite interpolation of the sampled reference, as the controller does
    from ddarm_idic.core.reference import ReferenceError, SampledReference
except ImportError:  # pragma: no cover - older trees without the module
    SampledReference = None

    class ReferenceError(ValueError):
        pass

NS = 1_000_000_000
IMPACT_WINDOW_S = 0.05  # s after the first contact counted as the impact transient
WEIGHTINGS = ("inertia", "identity")


class AnalysisError(ValueError):
    """The bag's content cannot give the requested analysis."""


class ReferenceSampler:
    """x_d(t), x_d'(t) (and R_d(t)) of one reference message at absolute times (ns).

    x_d: the task's position rows; x_d': all task rows (v_d, then omega_d on the orientation
    rows); R_d only for a task with orientation rows (None otherwise)."""

    def __init__(self, ref: Reference, axes: np.ndarray):
        axes = np.asarray(axes)
        position, self._orientation_rows = axes[axes < 3], axes[axes >= 3] - 3
        self.start_ns = ref.start_ns
        p = ref.positions[:, position]
        v = ref.velocities[:, position]
        a = ref.accelerations[:, position]
        self.times = ref.times
        self._hermite = None
        if SampledReference is not None and np.all(np.isfinite(v)) and np.all(np.isfinite(a)):
            try:
                self._hermite = SampledReference(ref.times, p, v, a)
            except ReferenceError as exc:
                raise AnalysisError(f"{REFERENCE}: {exc}") from None
        self._p = p
        if not np.all(np.isfinite(v)):  # no velocities in the message: differentiate the points
            v = np.gradient(p, ref.times, axis=0) if len(ref.times) > 1 else np.zeros_like(p)
        self._v = v
        self._rotation = None
        if self._orientation_rows.size:
            self._rotation = _rotation_sampler(ref)

    def __call__(self, t_ns: np.ndarray):
        s = (np.asarray(t_ns, dtype=np.int64) - self.start_ns) / NS
        if self._hermite is not None:
            out = [self._hermite.sample(float(si)) for si in s]
            x, v, a = (np.array([o[k] for o in out]).reshape(len(s), -1) for k in range(3))
        else:
            # linear interpolation; before the first / after the last point: hold it, at rest
            x = np.column_stack([np.interp(s, self.times, self._p[:, j])
                                 for j in range(self._p.shape[1])]
                                ) if self._p.shape[1] else np.zeros((len(s), 0))
            v = np.column_stack([np.interp(s, self.times, self._v[:, j])
                                 for j in range(self._v.shape[1])]
                                ) if self._v.shape[1] else np.zeros((len(s), 0))
            outside = (s < self.times[0]) | (s >= self.times[-1])
            v[outside] = 0.0
            a = np.full_like(v, np.nan)  # not known without the message's accelerations
        self.last_acceleration = a  # x_d'' (position rows) at the times of the last call
        if self._rotation is None:
            return x, v, None
        samples = [self._rotation.sample(float(si)) for si in s]
        R = np.array([o[0] for o in samples])
        w = np.array([o[1] for o in samples])[:, self._orientation_rows]
        return x, np.hstack((v, w)), R

    @property
    def end_ns(self) -> int:
        return self.start_ns + int(round(self.times[-1] * NS))


def _rotation_sampler(ref: Reference) -> SampledRotation:
    """R_d(t) of a reference message, interpolated as the controller does."""
    quaternions = ref.quaternions
    if quaternions is None or not np.all(np.isfinite(quaternions)):
        raise AnalysisError(f"{REFERENCE}: the task has orientation rows but the points carry "
                            "no rotation")
    norms = np.linalg.norm(quaternions, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-6):
        raise AnalysisError(f"{REFERENCE}: the task has orientation rows but the rotations are not "
                            "unit quaternions")
    R = np.array([np.asarray(pin.Quaternion(w, x, y, z).toRotationMatrix())
                  for x, y, z, w in quaternions])
    w = ref.angular_velocities if ref.angular_velocities is not None else np.zeros((len(R), 3))
    dw = (ref.angular_accelerations if ref.angular_accelerations is not None
          else np.zeros((len(R), 3)))
    try:
        return SampledRotation(ref.times, R, np.nan_to_num(w), np.nan_to_num(dw))
    except ReferenceError as exc:
        raise AnalysisError(f"{REFERENCE}: {exc}") from None


def contact_normal(normal_axis) -> np.ndarray:
    """The unit contact normal (base frame) for ``normal_axis``: an axis name (x, y, z, or -x,
    -y, -z) or three numbers; AnalysisError otherwise."""
    if isinstance(normal_axis, str):
        name = normal_axis.strip().lower()
        sign = -1.0 if name.startswith("-") else 1.0
        name = name.lstrip("+-")
        if name not in AXIS_INDEX:
            raise AnalysisError("normal axis must be x, y, z (or -x, -y, -z) or 3 numbers, "
                                f"got '{normal_axis}'")
        normal = np.zeros(3)
        normal[AXIS_INDEX[name]] = sign
        return normal
    normal = np.asarray(normal_axis, dtype=float)
    if normal.shape != (3,) or not np.all(np.isfinite(normal)) or not np.linalg.norm(normal) > 0.0:
        raise AnalysisError("the contact normal must be 3 finite numbers, not all 0, "
                            f"got {normal_axis}")
    return normal / np.linalg.norm(normal)


@dataclass
class Signals:
    """Fig. 3 signals at the analysed states (times in s since ``t0_ns``)."""

    t0_ns: int
    t: np.ndarray  # (N,)
    x: np.ndarray  # (N, mp): the position rows
    dx: np.ndarray  # (N, m): all task rows
    x_d: np.ndarray
    dx_d: np.ndarray
    dx_N: np.ndarray  # (N, r)
    dx_Nd: np.ndarray
    manipulability: np.ndarray  # (N,)
    tau: np.ndarray | None  # (N, n) efforts, or (K, n) commands at tau_t
    tau_t: np.ndarray | None
    tau_source: str
    f: np.ndarray  # (N, m) contact force in the base frame (task axes) at the states
    wrench_t: np.ndarray  # (M,) every wrench sample
    wrench_base: np.ndarray  # (M, 3) in the base frame
    normal_axis: int  # the base axis nearest to the normal (labels)
    task_axes: np.ndarray  # all task rows (0-2 position, 3-5 orientation)
    joint_names: list
    contact_start: float | None  # s, first / last sample with |f| > threshold
    contact_end: float | None
    path_start: float  # s, of the first reference
    path_end: float
    null_error_h: np.ndarray | None = None  # (N,) ||q_h' - q_hd'||_H, W = H (sqrt(J))
    normal: np.ndarray | None = None  # (3,) unit contact normal, base frame
    orientation_error: np.ndarray | None = None  # (N,) |log(R_d R^T)| (rad), orientation tasks
    basis: str = "euclidean"
    objective: str = "manipulability"
    ddx_d: np.ndarray | None = None  # (N, mp) x_d'' of the position rows
    q: np.ndarray | None = None  # (N, n) the analysed states
    dq: np.ndarray | None = None

    @property
    def position_axes(self) -> np.ndarray:
        """The task rows that are position rows (the columns of x, x_d)."""
        return self.task_axes[self.task_axes < 3]

    @property
    def error(self) -> np.ndarray:
        """|x_d - x| (position rows) at the states."""
        return np.linalg.norm(self.x_d - self.x, axis=1)

    @property
    def normal_force(self) -> np.ndarray:
        """The base-frame force component along the contact normal, every wrench sample."""
        if self.normal is None:
            return self.wrench_base[:, self.normal_axis]
        return self.wrench_base @ self.normal


def recompute(run: RunData, arm: ArmModel, kappa: float = 100.0, weighting: str = "inertia",
              contact_threshold: float = 1.0, normal_axis="x", basis: str = "euclidean",
              objective: str = "manipulability") -> Signals:
    """Recompute the Fig. 3 signals from ``run`` with the core (module docstring)."""
    if weighting not in WEIGHTINGS:
        raise AnalysisError(f"weighting must be one of {WEIGHTINGS}, got '{weighting}'")
    if basis not in BASES:
        raise AnalysisError(f"basis must be one of {BASES}, got '{basis}'")
    if objective not in OBJECTIVES:
        raise AnalysisError(f"objective must be one of {OBJECTIVES}, got '{objective}'")
    if not (np.isfinite(kappa) and kappa >= 0.0):
        raise AnalysisError(f"kappa must be finite and >= 0, got {kappa}")
    normal = contact_normal(normal_axis)
    if not run.references:
        raise AnalysisError("the bag has no /idic/reference: no desired trajectory to compare with")
    axes = arm.task_axes
    N, n, m, r = len(run.t), arm.n, arm.m, arm.r
    mp = len(arm.position_axes)
    x = np.empty((N, mp))
    dx = np.empty((N, m))
    dx_N = np.empty((N, r))
    dx_Nd = np.empty((N, r))
    manip = np.empty(N)
    null_error_h = np.empty(N)
    R_arm = np.empty((N, 3, 3)) if arm.has_orientation else None
    rotations = None
    frame_id = None
    if run.wrench_t.size and run.wrench_frame not in ("", arm.base_frame, "world"):
        try:
            frame_id = arm.frame_id(run.wrench_frame)
        except ModelError as exc:
            raise AnalysisError(f"{WRENCH} frame: {exc}") from None
        rotations = np.empty((N, 3, 3))
    V = None
    identity = np.eye(n)
    for i in range(N):
        q, dq = run.q[i], run.dq[i]
        terms = robot_terms(arm, q, dq)
        W = terms.H if weighting == "inertia" else identity
        V = (null_space_basis(terms.J, V) if basis == "euclidean"
             else null_space_basis(terms.J, V, W))
        dx_N[i] = null_space_jacobian(V, W) @ dq
        if objective == "manipulability":
            grad_m = manipulability_gradient_from(terms.J, jacobian_partial_derivatives(arm, q))
        else:
            grad_m = objective_gradient(objective, arm, q)
        dx_Nd[i] = null_velocity_reference_from(null_inertia(V, terms.H), V, grad_m, kappa)
        null_error_h[i] = null_velocity_error_h(terms.J, terms.H, dq, grad_m, kappa)
        manip[i] = manipulability(terms.J)
        x[i], dx[i] = terms.x, terms.dx
        if R_arm is not None:
            R_arm[i] = terms.R
        if rotations is not None:
            rotations[i] = frame_rotation(arm, q, frame_id)

    # desired values: the reference in force at each sample
    samplers = [ReferenceSampler(ref, axes) for ref in run.references]
    received = np.array([ref.received_ns for ref in run.references], dtype=np.int64)
    active = np.clip(np.searchsorted(received, run.t, side="right") - 1, 0, None)
    x_d = np.empty((N, mp))
    ddx_d = np.empty((N, mp))
    dx_d = np.empty((N, m))
    R_d = np.empty((N, 3, 3)) if arm.has_orientation else None
    for k, sampler in enumerate(samplers):
        sel = active == k
        if sel.any():
            x_d[sel], dx_d[sel], R_sel = sampler(run.t[sel])
            ddx_d[sel] = sampler.last_acceleration
            if R_d is not None:
                R_d[sel] = R_sel
    e_o = None
    if R_d is not None:
        e_o = np.array([np.linalg.norm(orientation_error(R_d[i], R_arm[i])) for i in range(N)])

    # wrench: base frame at every sample (rotation of the nearest analysed state)
    if run.wrench_t.size:
        nearest = _nearest(run.t, run.wrench_t)
        if rotations is None:
            wrench_base = run.wrench_force.copy()
        else:
            wrench_base = np.einsum("kij,kj->ki", rotations[nearest], run.wrench_force)
        at_states = _nearest(run.wrench_t, run.t)
        if frame_id is None:  # base frame: the task rows of the wrench (f; 0) at the origin
            f = np.hstack((run.wrench_force[at_states], np.zeros((N, 3))))[:, axes]
        else:
            f = np.array([force_in_task_axes(arm, run.q[i], frame_id, run.wrench_force[j])
                          for i, j in enumerate(at_states)])
        # a state far from any wrench sample has no force measurement
        far = np.abs(run.wrench_t[at_states] - run.t) > _typical_step(run.wrench_t)
        f[far] = np.nan
    else:
        wrench_base = np.zeros((0, 3))
        f = np.full((N, m), np.nan)

    t0 = min(ref.start_ns for ref in run.references)
    if not run.t[0] - 3600 * NS <= t0 <= run.t[-1] + 3600 * NS:  # stamps from another clock
        t0 = int(run.t[0])
    contact = np.flatnonzero(np.linalg.norm(run.wrench_force, axis=1) > contact_threshold) \
        if run.wrench_t.size else np.array([], dtype=int)
    contact_start = (run.wrench_t[contact[0]] - t0) / NS if contact.size else None
    contact_end = (run.wrench_t[contact[-1]] - t0) / NS if contact.size else None

    tau, tau_t, source = None, None, "none"
    if run.effort is not None:
        tau, tau_t, source = run.effort, (run.t - t0) / NS, f"{JOINT_STATES} effort"
    elif run.commands is not None and run.commands.values.shape[1] == n:
        tau, tau_t, source = run.commands.values, (run.commands.t - t0) / NS, COMMANDS
    first = samplers[int(np.argmin([s.start_ns for s in samplers]))]
    return Signals(
        t0_ns=int(t0), t=(run.t - t0) / NS, x=x, dx=dx, x_d=x_d, dx_d=dx_d, dx_N=dx_N, dx_Nd=dx_Nd,
        manipulability=manip, tau=tau, tau_t=tau_t, tau_source=source, f=f,
        wrench_t=(run.wrench_t - t0) / NS, wrench_base=wrench_base,
        normal_axis=int(np.argmax(np.abs(normal))), task_axes=axes,
        joint_names=list(arm.joint_names),
        contact_start=contact_start, contact_end=contact_end,
        path_start=(first.start_ns - t0) / NS, path_end=(first.end_ns - t0) / NS,
        null_error_h=null_error_h, normal=normal, orientation_error=e_o, basis=basis,
        objective=objective, ddx_d=ddx_d, q=run.q, dq=run.dq,
    )


def _nearest(sorted_t: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Index in ``sorted_t`` of the element nearest to each ``query`` time."""
    idx = np.clip(np.searchsorted(sorted_t, query), 1, len(sorted_t) - 1) if len(sorted_t) > 1 \
        else np.zeros(len(query), dtype=int)
    if len(sorted_t) > 1:
        left = sorted_t[idx - 1]
        idx = np.where(np.abs(query - left) <= np.abs(sorted_t[idx] - query), idx - 1, idx)
    return idx


def _typical_step(t: np.ndarray) -> float:
    steps = np.diff(t)
    steps = steps[steps > 0]
    return float(np.median(steps)) * 1.5 if steps.size else np.inf


def _stats(values: np.ndarray) -> dict | None:
    values = values[np.isfinite(values)]
    if not values.size:
        return None
    return {"max": float(values.max()), "rms": float(np.sqrt(np.mean(values**2))),
            "samples": int(values.size)}


def metrics(sig: Signals, run: RunData, kappa: float, weighting: str, rate: float,
            contact_threshold: float, arm: ArmModel | None = None,
            contact: dict | None = None) -> dict:
    """metrics.json: tracking errors per contact phase, forces, null motion, m(q), torques, run.

    With ``arm`` and ``contact`` (``point``, ``stiffness`` of the contact plane, the gains
    ``Kd``, ``Bd`` (m x m) and ``alpha``): the K_d-predicted contact force (as the core's
    ``scenario``: f* = (K_nn d + B_nn v_n + Lambda_nn a_n) / (alpha + K_nn / K_e), d the
    reference's depth beyond the surface, v_n, a_n its normal rates, Lambda_nn of the task
    inertia (J H^-1 J^T)^-1) at the analysed states in contact."""
    err = sig.error
    if sig.contact_start is None:
        phases = {"before_contact": np.ones_like(err, bool),
                  "during_contact": np.zeros_like(err, bool),
                  "after_contact": np.zeros_like(err, bool)}
    else:
        phases = {"before_contact": sig.t < sig.contact_start,
                  "during_contact": (sig.t >= sig.contact_start) & (sig.t <= sig.contact_end),
                  "after_contact": sig.t > sig.contact_end}
    null_err = np.linalg.norm(sig.dx_N - sig.dx_Nd, axis=1)
    fn = sig.normal_force
    in_contact = np.linalg.norm(sig.wrench_base, axis=1) > contact_threshold
    force = {"peak_normal_N": None, "peak_magnitude_N": None, "mean_normal_in_contact_N": None,
             "at_deepest_reference_N": None, "deepest_reference_time_s": None,
             "contact_samples": int(in_contact.sum())}
    if fn.size:
        force["peak_normal_N"] = float(fn.max())
        force["peak_magnitude_N"] = float(np.linalg.norm(sig.wrench_base, axis=1).max())
        force["peak_time_s"] = float(sig.wrench_t[int(np.argmax(fn))])
        if in_contact.any():
            force["mean_normal_in_contact_N"] = float(fn[in_contact].mean())
            # the quasi-static part, without the impact transient
            settled = in_contact & (sig.wrench_t > sig.contact_start + IMPACT_WINDOW_S)
            if settled.any():
                force["peak_normal_after_impact_N"] = float(fn[settled].max())
        # the desired point deepest along the normal, while the path runs
        normal_rows = _normal_on_position_rows(sig)
        if np.any(normal_rows != 0.0):
            on_path = (sig.t >= sig.path_start) & (sig.t <= sig.path_end)
            depth = np.where(on_path, sig.x_d @ normal_rows, -np.inf)
            i = int(np.argmax(depth))
            j = int(_nearest(sig.wrench_t, np.array([sig.t[i]]))[0])
            force["deepest_reference_time_s"] = float(sig.t[i])
            force["at_deepest_reference_N"] = float(fn[j])
    if arm is not None and contact is not None and sig.contact_start is not None:
        force.update(predicted_contact_force(sig, arm, contact))
    torque = None
    if sig.tau is not None:
        torque = {"source": sig.tau_source,
                  "peak_abs_Nm": dict(zip(sig.joint_names, np.abs(sig.tau).max(axis=0).tolist()))}
    span = run.joint_state_span_ns
    out = {
        "bag": str(run.path),
        "storage": run.storage,
        "sim_duration_s": (span[1] - span[0]) / NS,
        "time_origin_ns": sig.t0_ns,
        "path_start_s": sig.path_start,
        "path_end_s": sig.path_end,
        "analysis": {"rate_hz": rate, "states_analysed": int(len(sig.t)), "kappa": kappa,
                     "weighting": weighting, "contact_threshold_N": contact_threshold,
                     "normal_axis": "xyz"[sig.normal_axis]},
        "message_counts": dict(sorted(run.counts.items())),
        "first_contact_time_s": sig.contact_start,
        "last_contact_time_s": sig.contact_end,
        "tracking_error_m": {name: _stats(err[mask]) for name, mask in phases.items()},
        "contact_force": force,
        "null_velocity_error": _stats(null_err),
        "null_velocity_error_median": _null_error_medians(sig, null_err),
        "orientation_error_rad": None if sig.orientation_error is None else {
            name: _stats(sig.orientation_error[mask]) for name, mask in phases.items()},
        "task": {"rows": [["x", "y", "z", "rx", "ry", "rz"][a] for a in sig.task_axes],
                 "n": int(len(sig.joint_names)), "m": int(len(sig.task_axes)),
                 "r": int(sig.dx_N.shape[1]), "basis": sig.basis, "objective": sig.objective},
        "manipulability_range": [float(sig.manipulability.min()), float(sig.manipulability.max())],
        "torque": torque,
        "controller_consistency": controller_consistency(sig, run),
    }
    if run.recorder_summary:
        out["recorder"] = {k: run.recorder_summary.get(k) for k in ("received", "written", "lost")}
    return out


def _normal_on_position_rows(sig: Signals) -> np.ndarray:
    """The contact normal's components on the task's position rows (the columns of x_d)."""
    normal = sig.normal if sig.normal is not None else np.eye(3)[sig.normal_axis]
    return normal[sig.position_axes]


def _null_error_medians(sig: Signals, null_err: np.ndarray) -> dict:
    """Median |x_N' - x_Nd'| before contact (on the path), in contact, and its largest value
    in the impact window (the first IMPACT_WINDOW_S of contact)."""
    on_path = (sig.t >= sig.path_start) & (sig.t <= sig.path_end)
    out = {"free": None, "contact": None, "impact_max": None}
    if sig.contact_start is None:
        out["free"] = float(np.median(null_err[on_path])) if on_path.any() else None
        return out
    free = on_path & (sig.t < sig.contact_start)
    touching = (sig.t >= sig.contact_start) & (sig.t <= sig.contact_end)
    impact = (sig.t >= sig.contact_start) & (sig.t < sig.contact_start + IMPACT_WINDOW_S)
    out["free"] = float(np.median(null_err[free])) if free.any() else None
    out["contact"] = float(np.median(null_err[touching])) if touching.any() else None
    out["impact_max"] = float(null_err[impact].max()) if impact.any() else None
    return out


def predicted_contact_force(sig: Signals, arm: ArmModel, contact: dict) -> dict:
    """The K_d-predicted force f* (see :func:`metrics`) against the measured one, at the
    analysed states in contact: means over the contact and after the impact window, and at
    the deepest reference point."""
    normal_rows = np.zeros(arm.m)
    mp = len(arm.position_axes)
    normal_rows[:mp] = _normal_on_position_rows(sig)
    Kd, Bd = np.asarray(contact["Kd"], dtype=float), np.asarray(contact["Bd"], dtype=float)
    K_nn, B_nn = float(normal_rows @ Kd @ normal_rows), float(normal_rows @ Bd @ normal_rows)
    point = np.asarray(contact["point"], dtype=float)[sig.position_axes]
    stiffness, alpha = float(contact["stiffness"]), float(contact["alpha"])
    touching = np.flatnonzero((sig.t >= sig.contact_start) & (sig.t <= sig.contact_end)
                              & np.isfinite(sig.f).all(axis=1))
    if not touching.size:
        return {}
    n_p = normal_rows[:mp]
    predicted = np.empty(touching.size)
    for k, i in enumerate(touching):
        terms = robot_terms(arm, sig.q[i], sig.dq[i])
        Lambda_nn = float(normal_rows @ task_inertia(terms.J, terms.H) @ normal_rows)
        depth = float(n_p @ (sig.x_d[i] - point))
        v_n, a_n = float(n_p @ sig.dx_d[i, :mp]), float(n_p @ sig.ddx_d[i])
        predicted[k] = max((K_nn * depth + B_nn * v_n + Lambda_nn * a_n)
                           / (alpha + K_nn / stiffness), 0.0)
    measured = sig.f[touching][:, :mp] @ n_p
    settled = sig.t[touching] >= sig.contact_start + IMPACT_WINDOW_S
    deepest = int(np.argmax(sig.x_d[touching] @ n_p))
    return {
        "contact_mean_at_states_N": float(measured.mean()),
        "contact_mean_predicted_N": float(predicted.mean()),
        "settled_mean_at_states_N": float(measured[settled].mean()) if settled.any() else None,
        "settled_mean_predicted_N": float(predicted[settled].mean()) if settled.any() else None,
        "deepest_point_at_state_N": float(measured[deepest]),
        "deepest_point_predicted_N": float(predicted[deepest]),
    }


def controller_consistency(sig: Signals, run: RunData) -> dict | None:
    """Largest difference between what the controller published and what was recomputed.

    The controller's unstamped topics (x_N', x_Nd', m) are aligned with its stamped
    ``/idic/task_error`` (same tick, same order) when their counts agree.
    """
    err = run.controller.get(TASK_ERROR)
    if err is None or len(sig.t) < 2:
        return None
    t_err = (err.t - sig.t0_ns) / NS
    idx = _nearest(sig.t, t_err)
    close = np.abs(sig.t[idx] - t_err) < 1e-6  # the tick states the analysis kept
    if not close.any():
        return None
    out = {"ticks_compared": int(close.sum())}
    e = sig.x_d - sig.x
    out["task_error_max_diff_m"] = float(
        np.abs(err.values[close][:, sig.position_axes] - e[idx[close]]).max())
    for topic, ours, key in (
            (NULL_VELOCITY, sig.dx_N, "null_velocity_max_diff"),
            (NULL_VELOCITY_REFERENCE, sig.dx_Nd, "null_velocity_reference_max_diff"),
            (MANIPULABILITY, sig.manipulability[:, None], "manipulability_max_diff")):
        series = run.controller.get(topic)
        if (series is not None and len(series.t) == len(err.t)
                and series.values.shape[1] == ours.shape[1]):
            out[key] = float(np.abs(series.values[close] - ours[idx[close]]).max())
    return out


__all__ = ["AnalysisError", "BagReadError", "Signals", "recompute", "metrics"]
