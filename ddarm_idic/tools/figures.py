"""Fig. 3 of the paper from :class:`ddarm_idic.tools.analysis.Signals` (matplotlib, Agg).

Six panels: (a) Cartesian position vs desired, (b) Cartesian velocity vs desired,
(c) null-motion velocity x_N' vs its reference x_Nd', (d) manipulability, (e) joint
torques, (f) normal contact force.  :func:`write_figures` saves one sheet with all six
(``fig3.png``) and one file per panel (``fig3a_position.png`` ...); the contact interval
is shaded in every panel.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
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
    if key == "a":
        for j, axis in enumerate(sig.task_axes):
            name = AXIS_NAMES[axis]
            ax.plot(t, sig.x[:, j], color=COLORS[j], lw=1.4, label=f"{name}")
            ax.plot(t, sig.x_d[:, j], color=COLORS[j], lw=1.0, ls="--", label=f"{name}$_d$")
        _finish(ax, "position (m)")
    elif key == "b":
        for j, axis in enumerate(sig.task_axes):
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
            ax.plot(t, sig.dx_Nd[:, j], color=COLORS[j + 1], lw=1.0, ls="--", label=f"$\\dot x{subd}$")
        _finish(ax, "null velocity (rad/s)")
    elif key == "d":
        ax.plot(t, sig.manipulability, color=COLORS[0], lw=1.4, label="m(q)")
        _finish(ax, "m(q) = sqrt(det(J J$^T$))")
    elif key == "e":
        if sig.tau is None:
            ax.text(0.5, 0.5, "no torques in the bag", ha="center", va="center", transform=ax.transAxes)
        else:
            step = "post" if sig.tau_source.startswith("/effort") else None
            for j, name in enumerate(sig.joint_names):
                if step:
                    ax.step(sig.tau_t, sig.tau[:, j], where=step, color=COLORS[j % 5], lw=1.2, label=name)
                else:
                    ax.plot(sig.tau_t, sig.tau[:, j], color=COLORS[j % 5], lw=1.2, label=name)
        _finish(ax, "torque (N m)", legend=sig.tau is not None)
    elif key == "f":
        if sig.wrench_t.size:
            tt, ff = _thin(sig.wrench_t, sig.normal_force)
            ax.plot(tt, ff, color=COLORS[3], lw=1.0, label=f"$f_{AXIS_NAMES[sig.normal_axis]}$ (base)")
            _finish(ax, "force (N)")
        else:
            ax.text(0.5, 0.5, "no /ft_sensor/wrench in the bag", ha="center", va="center",
                    transform=ax.transAxes)
            _finish(ax, "force (N)", legend=False)
    ax.set_xlim(min(t[0], sig.wrench_t[0] if sig.wrench_t.size else t[0]), t[-1])


def write_figures(sig, out: Path, title: str = "") -> list:
    """fig3.png (six panels) and one PNG per panel in ``out``; returns the paths written."""
    out = Path(out)
    paths = []
    fig, axes = plt.subplots(3, 2, figsize=(13, 11), constrained_layout=True)
    for ax, (key, _, label) in zip(axes.ravel(), PANELS):
        draw_panel(ax, key, sig)
        ax.set_title(f"({key}) {label}", loc="left", fontsize=11)
    if title:
        fig.suptitle(title, fontsize=12)
    paths.append(out / "fig3.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    for key, name, label in PANELS:
        fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
        draw_panel(ax, key, sig)
        ax.set_title(f"Fig. 3({key}) {label}", loc="left", fontsize=11)
        paths.append(out / f"fig3{key}_{name}.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths
