"""Fig. 3 of the paper from :class:`ddarm_idic.analysis.run_metrics.Signals` (matplotlib, Agg).

Six panels: (a) Cartesian position vs desired, (b) Cartesian velocity vs desired,
(c) null-motion velocity x_N' vs its reference x_Nd', (d) manipulability, (e) joint
torques, (f) normal contact force; for a task with orientation rows also (g) the
orientation error |log(R_d R^T)| and (h) the position error |p_d - p| (log scale), and (a),
(b) show the position rows.  :func:`write_figures` saves one sheet with all panels
(``fig3.png``) and one file per panel (``fig3a_position.png`` ...); the contact interval
is shaded in every panel.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PANELS = (
    ("a", "position", "Cartesian position"),
    ("b", "velocity", "Cartesian velocity"),
    ("c", "null_velocity", "Null-motion velocity"),
    ("d", "manipulability", "Manipulability"),
    ("e", "torque", "Joint torques"),
    ("f", "contact_force", "Normal contact force"),
)
ORIENTATION_PANELS = (
    ("g", "orientation_error", "Orientation error"),
    ("h", "position_error", "Position error"),
)
AXIS_NAMES = "xyz"
COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")
MAX_PLOT_POINTS = 20000  # per line; the force keeps its extremes when thinned


def _thin(t, y, limit=MAX_PLOT_POINTS):
    """At most ~``limit`` points, keeping each block's min and max (spikes stay visible)."""
    if len(t) <= limit:
        return t, y
    block = int(np.ceil(len(t) / (limit / 2)))
    n = len(t) // block * block
    tb, yb = t[:n].reshape(-1, block), y[:n].reshape(-1, block)
    lo, hi = yb.argmin(axis=1), yb.argmax(axis=1)
    rows = np.arange(len(tb))
    first = np.minimum(lo, hi)
    second = np.maximum(lo, hi)
    tt = np.column_stack((tb[rows, first], tb[rows, second])).ravel()
    yy = np.column_stack((yb[rows, first], yb[rows, second])).ravel()
    return np.concatenate((tt, t[n:])), np.concatenate((yy, y[n:]))


def _shade(ax, sig):
    if sig.contact_start is not None:
        ax.axvspan(sig.contact_start, sig.contact_end, color="0.85", zorder=0, lw=0,
                   label="contact")


def _finish(ax, ylabel, legend=True):
    ax.set_xlabel("t (s) from the path start")
    ax.set_ylabel(ylabel)
    ax.grid(True, lw=0.4, alpha=0.6)
    if legend:
        ax.legend(fontsize=8, loc="best", framealpha=0.85)


def draw_panel(ax, key, sig):
    """Draw panel ``key`` (a-f) of Fig. 3 on ``ax``."""
    _shade(ax, sig)
    t = sig.t
    position_axes = getattr(sig, "position_axes", sig.task_axes)
    if key == "a":
        for j, axis in enumerate(position_axes):
            name = AXIS_NAMES[axis]
            ax.plot(t, sig.x[:, j], color=COLORS[j], lw=1.4, label=f"{name}")
            ax.plot(t, sig.x_d[:, j], color=COLORS[j], lw=1.0, ls="--", label=f"{name}$_d$")
        _finish(ax, "position (m)")
    elif key == "b":
        for j, axis in enumerate(position_axes):
            name = AXIS_NAMES[axis]
            ax.plot(t, sig.dx[:, j], color=COLORS[j], lw=1.4, label=f"$\\dot {name}$")
            ax.plot(t, sig.dx_d[:, j], color=COLORS[j], lw=1.0, ls="--", label=f"$\\dot {name}_d$")
        _finish(ax, "velocity (m/s)")
    elif key == "c":
        r = sig.dx_N.shape[1]
        for j in range(r):
            sub = f"_{{N{j + 1}}}" if r > 1 else "_N"
            subd = f"_{{N{j + 1}d}}" if r > 1 else "_{Nd}"
            ax.plot(t, sig.dx_N[:, j], color=COLORS[j], lw=1.4, label=f"$\\dot x{sub}$")
            ax.plot(t, sig.dx_Nd[:, j], color=COLORS[j + 1], lw=1.0, ls="--",
                    label=f"$\\dot x{subd}$")
        _finish(ax, "null velocity (rad/s)")
    elif key == "d":
        ax.plot(t, sig.manipulability, color=COLORS[0], lw=1.4, label="m(q)")
        _finish(ax, "m(q) = sqrt(det(J J$^T$))")
    elif key == "e":
        if sig.tau is None:
            ax.text(0.5, 0.5, "no torques in the bag", ha="center", va="center",
                    transform=ax.transAxes)
        else:
            step = "post" if sig.tau_source.startswith("/effort") else None
            for j, name in enumerate(sig.joint_names):
                if step:
                    ax.step(sig.tau_t, sig.tau[:, j], where=step, color=COLORS[j % 5], lw=1.2,
                            label=name)
                else:
                    ax.plot(sig.tau_t, sig.tau[:, j], color=COLORS[j % 5], lw=1.2, label=name)
        _finish(ax, "torque (N m)", legend=sig.tau is not None)
    elif key == "f":
        if sig.wrench_t.size:
            tt, ff = _thin(sig.wrench_t, sig.normal_force)
            normal = getattr(sig, "normal", None)
            axis_aligned = normal is None or np.allclose(np.abs(normal), np.eye(3)[sig.normal_axis])
            label = (f"$f_{AXIS_NAMES[sig.normal_axis]}$ (base)"
                     if normal is None or (axis_aligned and normal[sig.normal_axis] > 0)
                     else "f along the contact normal")
            ax.plot(tt, ff, color=COLORS[3], lw=1.0, label=label)
            _finish(ax, "force (N)")
        else:
            ax.text(0.5, 0.5, "no /ft_sensor/wrench in the bag", ha="center", va="center",
                    transform=ax.transAxes)
            _finish(ax, "force (N)", legend=False)
    elif key == "g":
        ax.plot(t, sig.orientation_error * 1e3, color=COLORS[0], lw=1.2, label="|log(R$_d$ R$^T$)|")
        _finish(ax, "orientation error (mrad)")
    elif key == "h":
        ax.semilogy(t, np.maximum(sig.error * 1e3, 1e-9), color=COLORS[1], lw=1.2,
                    label="|p$_d$ - p|")
        _finish(ax, "position error (mm)")
    ax.set_xlim(min(t[0], sig.wrench_t[0] if sig.wrench_t.size else t[0]), t[-1])


def panels_of(sig) -> tuple:
    """The panels of ``sig``: Fig. 3's six, and (g), (h) for a task with orientation rows."""
    if getattr(sig, "orientation_error", None) is not None:
        return PANELS + ORIENTATION_PANELS
    return PANELS


def write_figures(sig, out: Path, title: str = "") -> list:
    """fig3.png (all panels) and one PNG per panel in ``out``; returns the paths written."""
    out = Path(out)
    paths = []
    panels = panels_of(sig)
    rows = len(panels) // 2
    fig, axes = plt.subplots(rows, 2, figsize=(13, 11 * rows / 3), constrained_layout=True)
    for ax, (key, _, label) in zip(axes.ravel(), panels):
        draw_panel(ax, key, sig)
        ax.set_title(f"({key}) {label}", loc="left", fontsize=11)
    if title:
        fig.suptitle(title, fontsize=12)
    paths.append(out / "fig3.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    for key, name, label in panels:
        fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
        draw_panel(ax, key, sig)
        ax.set_title(f"Fig. 3({key}) {label}", loc="left", fontsize=11)
        paths.append(out / f"fig3{key}_{name}.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


# ----------------------------------------------------------------------------- comparison sheet

LAW_COLORS = {
    "idic": "tab:blue",
    "identity_weighting": "tab:orange",
    "projected_osc": "tab:green",
    "no_null_control": "tab:red",
}
OTHER_COLORS = ("tab:purple", "tab:brown", "tab:pink", "tab:gray", "tab:olive", "tab:cyan")
IMPACT_ZOOM_S = (-0.05, 0.25)  # s around the first contact in the zoomed null-error panel


def comparison_colors(runs) -> dict:
    """One colour per run: the law's colour for the four laws, then the others in turn."""
    colors, spare = {}, iter(OTHER_COLORS * (1 + len(runs) // len(OTHER_COLORS)))
    for run in runs:
        colors[run.name] = LAW_COLORS.get(run.name) or next(spare)
    return colors


def _contact_span(runs):
    spans = [run.contact_interval for run in runs if run.contact_interval is not None]
    if not spans:
        return None
    return min(s[0] for s in spans), max(s[1] for s in spans)


def _shade_contact(ax, span):
    if span is not None:
        ax.axvspan(span[0], span[1], color="0.88", zorder=0, lw=0)


def _positive(y):
    """y with non-positive values masked (log axes)."""
    return np.where(y > 0, y, np.nan)


def _floor_log_axis(ax, series, decades=7):
    """Log axis from at most ``decades`` below the largest value (hides start-up zeros)."""
    values = np.concatenate([np.asarray(v, float)[np.isfinite(v)] for v in series] or [np.zeros(0)])
    values = values[values > 0]
    if values.size:
        top = float(values.max())
        ax.set_ylim(max(float(values.min()), top * 10.0**-decades) * 0.8, top * 1.5)


def _torque_limit(runs, outlier=3.0):
    """The torque panels' y range: 1.1 x the largest peak |tau| of the runs, leaving out a run
    whose peak exceeds ``outlier`` x the median peak (a law that saturates would flatten the
    others; its clipped peaks are flagged in the title).  None: matplotlib's own range."""
    peaks = sorted(float(np.abs(run.tau).max()) for run in runs if run.tau.size)
    if not peaks or peaks[-1] <= 0.0:
        return None
    median = float(np.median(peaks))
    kept = [p for p in peaks if p <= outlier * median] or peaks
    return 1.1 * kept[-1]


def write_comparison_figure(runs, path: Path, title: str = "") -> Path:
    """comparison.png: overlays of the runs (one colour each, contact shaded in grey).

    (a) task error |x_d - x|, (b) null velocity error ||q_h' - q_hd'||_H over the run and
    (c) zoomed around the impact, (d) contact force |f| around the contact, (e) m(q), and a
    row of joint torques, one panel per joint.
    """
    path = Path(path)
    colors = comparison_colors(runs)
    span = _contact_span(runs)
    n = max(len(run.joint_names) for run in runs)
    fig = plt.figure(figsize=(15, 12.5), constrained_layout=True)
    top, bottom = fig.subfigures(2, 1, height_ratios=[2.0, 1.0])
    axes = top.subplots(2, 3)
    torque_axes = np.atleast_1d(bottom.subplots(1, n, sharey=True))
    ax_err, ax_null, ax_zoom, ax_force, ax_m, ax_legend = axes.ravel()
    for run in runs:
        # IDIC drawn on top and a little wider: the laws that share its task part overlap it
        on_top = run.name == "idic"
        style = {"color": colors[run.name], "lw": 1.7 if on_top else 1.2, "label": run.name,
                 "zorder": 3 if on_top else 2}
        ax_err.semilogy(run.t, _positive(run.error * 1e3), **style)
        ax_null.semilogy(run.t, _positive(run.null_error), **style)
        ax_zoom.semilogy(run.t, _positive(run.null_error), marker=".", ms=3, **style)
        tt, ff = _thin(run.force_t, run.force)
        ax_force.plot(tt, ff, **style)
        ax_m.plot(run.t, run.manipulability, **style)
        for j, ax in enumerate(torque_axes[: run.tau.shape[1]]):
            ax.step(run.tau_t, run.tau[:, j], where="post", **style)
    for ax in (ax_err, ax_null, ax_zoom, ax_force, ax_m, *torque_axes):
        _shade_contact(ax, span)
        ax.grid(True, lw=0.4, alpha=0.6)
        ax.set_xlabel("t (s) from the path start")
    _floor_log_axis(ax_err, [run.error * 1e3 for run in runs])
    _floor_log_axis(ax_null, [run.null_error for run in runs])
    ax_err.set_title("(a) task error |x$_d$ − x|", loc="left")
    ax_err.set_ylabel("mm (log)")
    ax_null.set_title("(b) null velocity error ‖q̇$_h$ − q̇$_{hd}$‖$_H$", loc="left")
    ax_null.set_ylabel("√J (log)")
    ax_zoom.set_title("(c) null velocity error around the impact", loc="left")
    ax_zoom.set_ylabel("√J (log)")
    ax_force.set_title("(d) contact force |f|", loc="left")
    ax_force.set_ylabel("N")
    ax_m.set_title("(e) manipulability m(q)", loc="left")
    ax_m.set_ylabel("√det(J Jᵀ)")
    if span is not None:
        window = (span[0] + IMPACT_ZOOM_S[0], span[0] + IMPACT_ZOOM_S[1])
        ax_zoom.set_xlim(*window)
        _floor_log_axis(ax_zoom, [run.null_error[(run.t >= window[0]) & (run.t <= window[1])]
                                  for run in runs])
        margin = 0.1 * (span[1] - span[0]) + 0.05
        ax_force.set_xlim(span[0] - margin, span[1] + margin)
    names = runs[0].joint_names
    limit = _torque_limit(runs)
    for j, ax in enumerate(torque_axes):
        label = names[j] if j < len(names) else str(j + 1)
        clipped = limit is not None and any(
            run.tau.shape[1] > j and np.abs(run.tau[:, j]).max() > limit for run in runs)
        ax.set_title(f"({'fghijklmnop'[j % 11]}) torque {label}"
                     + (" (clipped)" if clipped else ""), loc="left")
        if limit is not None:
            ax.set_ylim(-limit, limit)
    torque_axes[0].set_ylabel("N m")
    ax_legend.axis("off")
    handles, labels = ax_err.get_legend_handles_labels()
    handles.append(matplotlib.patches.Patch(color="0.88", label="contact"))
    ax_legend.legend(handles, labels + ["contact"], loc="center", fontsize=11, frameon=False)
    if title:
        fig.suptitle(title, fontsize=13)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
