"""Maps of a sweep over two of its parameters (matplotlib, Agg): the verdict and a metric,
the parameter file's point marked (``sweep``, docs/tuning.md).

Rows on a grid of the two parameters give cells; the other swept parameters are fixed to the
``fix`` values, else each cell shows the worst verdict of its runs (and the number of stable
ones of them) and the largest value of the metric.  A cell where a joint saturated is hatched.
Rows that are not on a grid (a random sample) give scatter plots instead.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors  # noqa: E402
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .stability import VERDICTS  # noqa: E402
from .sweep import PARAMETERS, SweepError  # noqa: E402

VERDICT_COLORS = {"stable": "#4daf4a", "chatters": "#ff9f1c", "unstable": "#d7263d"}
MISSING_COLOR = "0.85"
#: a grid has at most this many values per axis (else the rows are drawn as points)
MAX_CELLS = 40


def _label(name: str) -> str:
    unit = PARAMETERS[name].unit if name in PARAMETERS else ""
    return f"{name} ({unit})" if unit else name


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _position(values: list, value) -> float | None:
    """Where ``value`` sits on an axis of the sorted ``values`` (cell index, interpolated
    between cells for a number between two of them), None outside."""
    if value in values:
        return float(values.index(value))
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values + [value]):
        return None
    if not values[0] <= value <= values[-1]:
        return None
    k = int(np.searchsorted(values, value)) - 1
    return k + (value - values[k]) / (values[k + 1] - values[k])


def _worst(verdicts) -> str:
    return max(verdicts, key=VERDICTS.index)


def write_map(rows, x: str, y: str, metric: str, path: Path, paper: dict | None = None,
              fix: dict | None = None, title: str = "") -> Path:
    """map of ``rows`` (runs.csv rows) over ``x`` and ``y``: the verdict (left) and ``metric``
    (right); ``paper``: the file's parameter values (a star where they fall)."""
    fix = fix or {}
    for name in (x, y, *fix):
        if name not in PARAMETERS:
            raise SweepError(f"map: unknown parameter '{name}'")
    rows = [row for row in rows if all(row.get(k) == v for k, v in fix.items())]
    if not rows:
        raise SweepError(f"map {x} x {y}: no runs with {fix}")
    if rows and metric not in rows[0]:
        raise SweepError(f"map: no column '{metric}' in runs.csv")
    xs = sorted({row[x] for row in rows}, key=_sort_key)
    ys = sorted({row[y] for row in rows}, key=_sort_key)
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 5.2), constrained_layout=True)
    others = sorted({name for name in PARAMETERS if name not in (x, y)
                     and len({row[name] for row in rows}) > 1})
    if len(xs) <= MAX_CELLS and len(ys) <= MAX_CELLS:
        _cells(left, right, rows, x, y, metric, xs, ys, paper or {})
    else:
        _points(left, right, rows, x, y, metric, paper or {})
    what = (f"worst of {', '.join(others)}" if others else "one run per cell")
    where = ", ".join(f"{k} = {_fmt(v)}" for k, v in fix.items())
    left.set_title(f"verdict ({what}{'; ' + where if where else ''})", fontsize=10)
    right.set_title(f"{metric} ({'largest over ' + ', '.join(others) if others else 'per run'})",
                    fontsize=10)
    if title:
        fig.suptitle(title, fontsize=12)
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _sort_key(value):
    return (0, value) if isinstance(value, (int, float)) else (1, str(value))


def _cells(left, right, rows, x, y, metric, xs, ys, paper):
    grid = {}
    for row in rows:
        grid.setdefault((xs.index(row[x]), ys.index(row[y])), []).append(row)
    codes = np.full((len(ys), len(xs)), np.nan)
    values = np.full((len(ys), len(xs)), np.nan)
    for (i, j), cell in grid.items():
        codes[j, i] = VERDICTS.index(_worst(row["verdict"] for row in cell))
        numbers = [row[metric] for row in cell if isinstance(row[metric], (int, float))
                   and not isinstance(row[metric], bool) and np.isfinite(row[metric])]
        if numbers:
            values[j, i] = max(numbers)
    cmap = matplotlib.colors.ListedColormap([VERDICT_COLORS[v] for v in VERDICTS])
    cmap = cmap.with_extremes(bad=MISSING_COLOR)
    left.imshow(np.ma.masked_invalid(codes), origin="lower", cmap=cmap, vmin=-0.5,
                vmax=len(VERDICTS) - 0.5, aspect="auto")
    for (i, j), cell in grid.items():
        stable = sum(row["verdict"] == "stable" for row in cell)
        if len(cell) > 1:
            left.text(i, j, f"{stable}/{len(cell)}", ha="center", va="center", fontsize=7)
        if any((row.get("saturated_s") or 0.0) > 0.0 for row in cell):
            left.add_patch(matplotlib.patches.Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False,
                                                        hatch="///", lw=0, color="0.25"))
    handles = [matplotlib.patches.Patch(color=VERDICT_COLORS[v], label=v) for v in VERDICTS]
    handles.append(matplotlib.patches.Patch(facecolor="white", hatch="///", edgecolor="0.25",
                                            label="a joint saturated"))
    left.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    finite = values[np.isfinite(values)]
    norm = None
    if finite.size and finite.min() > 0 and finite.max() / finite.min() > 100:
        norm = matplotlib.colors.LogNorm(finite.min(), finite.max())
    image = right.imshow(np.ma.masked_invalid(values), origin="lower", cmap="viridis",
                         aspect="auto", norm=norm)
    right.figure.colorbar(image, ax=right, label=metric)
    for ax in (left, right):
        ax.set_xticks(range(len(xs)), [_fmt(v) for v in xs], rotation=45 if len(xs) > 8 else 0,
                      fontsize=8)
        ax.set_yticks(range(len(ys)), [_fmt(v) for v in ys], fontsize=8)
        ax.set_xlabel(_label(x))
        ax.set_ylabel(_label(y))
        px, py = _position(xs, paper.get(x)), _position(ys, paper.get(y))
        if px is not None and py is not None:
            ax.plot(px, py, marker="*", ms=16, mfc="white", mec="black", ls="none",
                    label="the parameter file's point")
    right.legend(loc="upper left", bbox_to_anchor=(0.0, -0.12), fontsize=8, frameon=False)


def _points(left, right, rows, x, y, metric, paper):
    for verdict in VERDICTS:
        chosen = [row for row in rows if row["verdict"] == verdict]
        left.scatter([row[x] for row in chosen], [row[y] for row in chosen], s=14,
                     color=VERDICT_COLORS[verdict], label=verdict)
    left.legend(fontsize=8)
    numbers = [(row[x], row[y], row[metric]) for row in rows
               if isinstance(row[metric], (int, float)) and not isinstance(row[metric], bool)]
    if numbers:
        xv, yv, mv = zip(*numbers)
        image = right.scatter(xv, yv, c=mv, s=14, cmap="viridis")
        right.figure.colorbar(image, ax=right, label=metric)
    for ax in (left, right):
        ax.set_xlabel(_label(x))
        ax.set_ylabel(_label(y))
        if paper.get(x) is not None and paper.get(y) is not None:
            ax.plot(paper[x], paper[y], marker="*", ms=16, mfc="white", mec="black", ls="none")
