"""The soak benchmark's figures from recorded samples: percentiles, per-minute buckets, missed
control periods, stale events against driver gaps, the pass/fail rule (bench/README.md, "Soak").

ROS-free and pure (``bench/bench_soak.py`` runs the nodes and feeds these).
"""

from __future__ import annotations

import math

import numpy as np

NS = 1_000_000_000
MINUTE_NS = 60 * NS

#: The soak's acceptance (issue "Deploy it"): zero false stale stops, p99 latency <= 5 ms, RSS
#: growth <= 20 MB, tracking error before contact never above 2x the first minute's.
ACCEPTANCE = {
    "false_stale_stops": 0,
    "latency_p99_ms": 5.0,
    "rss_growth_mb": 20.0,
    "tracking_error_ratio_to_first_minute": 2.0,
}


def percentiles(values) -> dict:
    """count, p50, p99, max and mean of ``values`` (numpy's linear percentiles); the figures are
    None when there are no values."""
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 0:
        return {"count": 0, "p50": None, "p99": None, "max": None, "mean": None}
    return {"count": int(arr.size), "p50": float(np.percentile(arr, 50)),
            "p99": float(np.percentile(arr, 99)), "max": float(arr.max()),
            "mean": float(arr.mean())}


def minute_of(stamps_ns, start_ns: int) -> np.ndarray:
    """The minute (0, 1, ...) of each stamp from ``start_ns``: floor((t - start) / 60 s); stamps
    before the start get -1."""
    t = np.asarray(stamps_ns, dtype=np.int64) - np.int64(start_ns)
    minute = np.floor_divide(t, MINUTE_NS)
    minute[t < 0] = -1
    return minute


def bucket_by_minute(stamps_ns, values, start_ns: int, minutes: int) -> list:
    """``values`` split into ``minutes`` arrays by the minute of their stamps (samples before the
    start or after the last minute are left out)."""
    minute = minute_of(stamps_ns, start_ns)
    values = np.asarray(values)
    return [values[minute == k] for k in range(minutes)]


def missed_periods(tick_stamps_ns, period_ns: int, previous_ns=None) -> int:
    """Control periods without a tick: the periods the ticks span (their state stamps, first to
    last: round(span / period) + 1) less the ticks. A tick late within its period or the next
    one's early tick (the tick rule's tolerance) moves no count. ``previous_ns``: the last tick
    before these (a bucket continues the previous one)."""
    stamps = np.asarray(tick_stamps_ns, dtype=np.int64)
    if previous_ns is not None:
        stamps = np.concatenate([[np.int64(previous_ns)], stamps])
    s = np.unique(stamps)
    if s.size < 2:
        return 0
    spanned = int(np.rint((s[-1] - s[0]) / period_ns)) + 1
    return max(spanned - int(s.size), 0)


class GapTracker:
    """Gaps in a publisher's stamps, streamed: ``feed(stamp, sequence)`` per message.

    A gap is a stamp step of at least ``threshold_ns``; it is the publisher's own silence when
    the publication sequence numbers are consecutive (nothing was lost on the way), else
    ``lost`` (samples dropped before the reader: the stamps say nothing about the publisher)."""

    def __init__(self, threshold_ns: int):
        self.threshold_ns = int(threshold_ns)
        self.count = 0
        self.gaps = []  # (start stamp, end stamp, sequence step)
        self.max_gap_ns = 0
        self._last = None

    def feed(self, stamp_ns: int, sequence: int):
        self.count += 1
        if self._last is not None:
            last_stamp, last_seq = self._last
            step = stamp_ns - last_stamp
            if step > self.max_gap_ns:
                self.max_gap_ns = step
            if step >= self.threshold_ns:
                self.gaps.append((last_stamp, stamp_ns, sequence - last_seq))
        self._last = (stamp_ns, sequence)

    def silences(self, min_ns: int, period_ns: int = 1_000_000) -> list:
        """(start, end) of the publisher's own silences of at least ``min_ns``: a stamp step
        with consecutive sequence numbers, or one that the samples lost on the way (at one
        per ``period_ns``) cannot fill by ``min_ns``."""
        return [(a, b) for a, b, seq in self.gaps
                if b - a - (seq - 1) * period_ns >= min_ns]


def stale_windows(events_ns, warnings, timeout_ns: int, before_ns: int = NS) -> list:
    """The controller's silence before each stale event (``~/status`` seen at t): from its
    warning ``(t_warn, silence_ns)`` logged up to ``before_ns`` before t (the window
    [t_warn - silence, t_warn]), else [t - 2 timeout, t]."""
    windows = []
    for t in events_ns:
        match = [(tw, d) for tw, d in warnings if t - before_ns <= tw <= t + timeout_ns]
        if match:
            tw, d = max(match)
            windows.append((tw - d, tw))
        else:
            windows.append((t - 2 * timeout_ns, t))
    return windows


def classify_stale(windows, silences, timeout_ns: int) -> tuple[int, int]:
    """(false, explained) stale events from the controller's silence windows (lo, hi): one is
    explained when a driver silence of at least the stale timeout overlaps its window; every
    other one is a false stale stop (the driver was publishing, the controller missed it)."""
    explained = sum(1 for lo, hi in windows
                    if any(a <= hi and b >= lo and b - a >= timeout_ns for a, b in silences))
    return len(windows) - explained, explained


def minute_row(minute: int, ticks_ns, latency_ms, error_m, period_ns: int, previous_tick_ns=None,
               late_ms=None) -> dict:
    """The figures of one minute from its samples: ticks (state stamps of the commands), their
    latencies (ms), the tracking error (m)."""
    lat = percentiles(latency_ms)
    err = percentiles(np.asarray(error_m, dtype=float) * 1e3)
    late_ms = period_ns / 1e6 if late_ms is None else late_ms
    ticks = np.asarray(ticks_ns, dtype=np.int64)
    return {
        "minute": minute,
        "ticks": int(np.asarray(ticks_ns).size),
        "missed_periods": missed_periods(ticks_ns, period_ns, previous_tick_ns),
        "late_ticks": int((np.asarray(latency_ms, dtype=float) > late_ms).sum()),
        "max_tick_gap_ms": (float(np.diff(np.unique(ticks)).max()) / 1e6
                            if np.unique(ticks).size > 1 else None),
        "latency_ms": {k: lat[k] for k in ("p50", "p99", "max")},
        "tracking_error_mm": {k: err[k] for k in ("max", "p99", "mean")},
    }


def worst_ticks(err_stamp_ns, error_m, tick_ns, latency_ms, n: int = 5,
                before_ns: int = 20_000_000) -> list:
    """The ``n`` largest tracking errors of a minute, each with what the ticks before it did:
    [{stamp_ns, error_mm, latency_ms (of that tick, None if not received), latency_before_ms
    (the largest within ``before_ns`` before it), gap_before_ms (the longest step between ticks
    there)}], largest first. Whether an error follows a late command or a gap, or neither."""
    err_stamp = np.asarray(err_stamp_ns, dtype=np.int64)
    error = np.asarray(error_m, dtype=float)
    ticks = np.asarray(tick_ns, dtype=np.int64)
    latency = np.asarray(latency_ms, dtype=float)
    order = np.argsort(ticks, kind="stable")
    ticks, latency = ticks[order], latency[order]
    out = []
    for i in np.argsort(-error, kind="stable")[:n]:
        t = int(err_stamp[i])
        lo, hi = np.searchsorted(ticks, t - before_ns), np.searchsorted(ticks, t, side="right")
        window = ticks[lo:hi]
        own = np.flatnonzero(ticks == t)
        out.append({
            "stamp_ns": t, "error_mm": float(error[i]) * 1e3,
            "latency_ms": float(latency[own[0]]) if own.size else None,
            "latency_before_ms": float(latency[lo:hi].max()) if hi > lo else None,
            "gap_before_ms": float(np.diff(window).max()) / 1e6 if window.size > 1 else None,
        })
    return out


def verdict(summary: dict, acceptance: dict = ACCEPTANCE) -> dict:
    """Each acceptance check as {value, limit, pass}, and ``pass`` when all hold.

    ``summary``: ``false_stale_stops``, ``latency_p99_ms``, ``rss_growth_mb`` and
    ``tracking_error_max_mm`` (the per-minute maxima, the first minute first). A missing or
    non-finite figure fails its check."""
    errors = summary.get("tracking_error_max_mm") or []
    ratio = None
    if errors and errors[0] is not None and errors[0] > 0 and all(e is not None for e in errors):
        ratio = max(errors) / errors[0]
    values = {
        "false_stale_stops": summary.get("false_stale_stops"),
        "latency_p99_ms": summary.get("latency_p99_ms"),
        "rss_growth_mb": summary.get("rss_growth_mb"),
        "tracking_error_ratio_to_first_minute": ratio,
    }
    checks = {}
    for name, limit in acceptance.items():
        value = values[name]
        ok = value is not None and math.isfinite(value) and value <= limit
        checks[name] = {"value": value, "limit": limit, "pass": bool(ok)}
    return {"checks": checks, "pass": all(c["pass"] for c in checks.values())}
