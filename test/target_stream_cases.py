"""Helpers for the TargetStream tests (no tests here): a 250 Hz tick loop and the samples."""

from __future__ import annotations

import numpy as np

from ddarm_idic.core.laws import TaskReference
from ddarm_idic.runtime.target_stream import StreamLimits

DT_NS = 4_000_000  # 250 Hz
DT = DT_NS * 1e-9
LIMITS = StreamLimits(velocity=(0.5, 1.0), acceleration=(2.0, 4.0), jerk=(20.0, 40.0))


def at_rest(x, m=None, rotation=None):
    """A TaskReference at ``x`` at rest (m rows: len(x), or len(x) + 3 with a rotation)."""
    x = np.asarray(x, dtype=float)
    m = m or (len(x) + (3 if rotation is not None else 0))
    return TaskReference(x, np.zeros(m), np.zeros(m), rotation)


def run(stream, ticks, events=None, start=0):
    """Samples of ticks start .. start + ticks - 1; ``events[k](stream, t_ns)`` runs before the
    sample of tick k.  Returns dict of arrays: t (s), x, dx, ddx, rotation (or None)."""
    events = events or {}
    out = {"t": [], "x": [], "dx": [], "ddx": [], "rotation": []}
    for k in range(start, start + ticks):
        t_ns = k * DT_NS
        if k in events:
            events[k](stream, t_ns)
        ref = stream.sample(t_ns)
        out["t"].append(t_ns * 1e-9)
        out["x"].append(ref.x)
        out["dx"].append(ref.dx)
        out["ddx"].append(ref.ddx)
        out["rotation"].append(ref.rotation)
    result = {key: np.array(values) for key, values in out.items() if key != "rotation"}
    result["rotation"] = None if out["rotation"][0] is None else np.array(out["rotation"])
    return result


def quaternion(R):
    """x, y, z, w of a rotation matrix (an independent formula: Shepperd's, w >= 0 branch)."""
    R = np.asarray(R, dtype=float)
    w = 0.5 * np.sqrt(max(1.0 + np.trace(R), 0.0))
    if w > 1e-3:
        return [(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
                (R[1, 0] - R[0, 1]) / (4 * w), w]
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    q = np.zeros(4)
    q[i] = 0.5 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q[j] = (R[j, i] + R[i, j]) / (4 * q[i])
    q[k] = (R[k, i] + R[i, k]) / (4 * q[i])
    q[3] = (R[k, j] - R[j, k]) / (4 * q[i])
    return list(q)


def rotation_about(axis, angle):
    """Rodrigues' formula (independent of Pinocchio)."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rotation_angle(R):
    """Angle of a rotation matrix (arccos of (tr R - 1) / 2, clipped)."""
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def peaks(samples, rows):
    """(max |v|, max |a|, max |j|) over the samples, on the given dx rows (j: a's differences)."""
    dx, ddx = samples["dx"][:, rows], samples["ddx"][:, rows]
    jerk = np.diff(ddx, axis=0) / DT
    return (np.linalg.norm(dx, axis=1).max(), np.linalg.norm(ddx, axis=1).max(),
            np.linalg.norm(jerk, axis=1).max())
