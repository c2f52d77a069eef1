"""Derivatives of a serial chain's frame Jacobian, from the frame Jacobian itself.

For a chain of 1-DoF joints with a constant motion axis (revolute, prismatic, helical),
numbered so that joint i is an ancestor of joint j when i < j (Pinocchio orders joints
parents first), the LOCAL_WORLD_ALIGNED Jacobian of the end-effector point p has the
columns J_j = (v_j; omega_j): for a revolute joint v_j = z_j x (p - o_j), omega_j = z_j;
for a prismatic one v_j = z_j, omega_j = 0.  Joint i moves everything after it rigidly
with the angular rate omega_i, and moves p with the velocity v_i, so

    d omega_j / d q_i = omega_i x omega_j   (i < j),      0   (i >= j)
    d v_j / d q_i     = omega_i x v_j       (i <= j),     omega_j x v_i   (i > j)
                      = omega_min(i,j) x v_max(i,j)

Columns of joints that do not move the end-effector are zero and the formula gives
zero for them, as it should.  Along a velocity q', J' = sum_i (dJ/dq_i) q'_i gives

    v'_j = (sum_{k<=j} q'_k omega_k) x v_j + omega_j x (sum_{k>j} q'_k v_k).

The task rows are rows of the 6 x n LWA Jacobian: 0-2 the linear rows (J = dx/dq of the
end-effector point, eq. 1), 3-5 the angular rows (the angular velocity omega in the base
frame, for orientation tasks).  For an angular row

    d omega_j / d q_i = omega_i x omega_j  (i < j),  0  (i >= j),
    omega'_j = (sum_{k<=j} q'_k omega_k) x omega_j      (the k = j term is zero).

Both the numpy version (vectorised) and the loop version (compiled, see
:mod:`.small_linalg`) are here and tested against Pinocchio's time variation and finite
differences.
"""

from __future__ import annotations

import functools

import numpy as np

from .small_linalg import kernel

# Joint models with one degree of freedom about or along a fixed axis of the joint frame.
CHAIN_JOINTS = frozenset(
    f"JointModel{kind}"
    for kind in (
        "RX", "RY", "RZ", "RevoluteUnaligned",
        "PX", "PY", "PZ", "PrismaticUnaligned",
        "HX", "HY", "HZ", "HelicalUnaligned",
    )
)


def supports_chain_formula(model) -> bool:
    """True when every joint of the Pinocchio ``model`` is a 1-DoF joint of :data:`CHAIN_JOINTS`
    and the velocity index follows the joint order (so the formulas above apply)."""
    for index in range(1, model.njoints):
        joint = model.joints[index]
        if joint.shortname() not in CHAIN_JOINTS or joint.nv != 1 or joint.idx_v != index - 1:
            return False
    return True


@functools.lru_cache(maxsize=32)
def _partials_indices(n, axes):
    """Index arrays of the numpy version: min(i, j), max(i, j) and, for each task axis c,
    the rows of omega_c1, omega_c2, v_c1, v_c2 in J6
    ((omega x v)_c = omega_c1 v_c2 - omega_c2 v_c1)."""
    joints = np.arange(n)
    c = np.array(axes)[:, None, None]
    c1, c2 = (c + 1) % 3, (c + 2) % 3
    return (np.minimum.outer(joints, joints), np.maximum.outer(joints, joints),
            3 + c1, 3 + c2, c1, c2)


def _task_jacobian_partials_numpy(J6, axes):
    axes_tuple = tuple(axes.tolist())
    low, high, w1, w2, v1, v2 = _partials_indices(J6.shape[1], axes_tuple)
    if max(axes_tuple) < 3:  # position rows only
        cross = J6[w1, low] * J6[v2, high] - J6[w2, low] * J6[v1, high]  # (m, n, n): [a, i, j]
        return cross.transpose(1, 0, 2)
    angular = np.array(axes_tuple)[:, None, None] >= 3
    # angular row c: (omega_i x omega_j)_{c-3} for i < j; the index arrays were built from c,
    # and (c + 1) % 3 == (c - 3 + 1) % 3, so w1, w2 are the omega rows of c - 3 as well
    linear = J6[w1, low] * J6[v2, high] - J6[w2, low] * J6[v1, high]
    rotary = (J6[w1, low] * J6[w2, high] - J6[w2, low] * J6[w1, high]) * (low < high)
    return np.where(angular, rotary, linear).transpose(1, 0, 2)


@kernel(_task_jacobian_partials_numpy)
def task_jacobian_partials(J6, axes):
    """dJ/dq_i for every i, shape (n, m, n): out[i, a, j] = (omega_min(i,j) x v_max(i,j))[axes[a]]
    for a linear row, (omega_i x omega_j)[axes[a] - 3] (i < j, else 0) for an angular row,
    from the 6 x n LOCAL_WORLD_ALIGNED frame Jacobian J6 (rows: linear, then angular)."""
    n = J6.shape[1]
    m = axes.shape[0]
    out = np.empty((n, m, n))
    for a in range(m):
        c = axes[a]
        c1, c2 = (c + 1) % 3, (c + 2) % 3  # (w x v)_c = w_c1 v_c2 - w_c2 v_c1
        for i in range(n):
            for j in range(n):
                lo, hi = min(i, j), max(i, j)
                if c < 3:
                    out[i, a, j] = J6[3 + c1, lo] * J6[c2, hi] - J6[3 + c2, lo] * J6[c1, hi]
                elif i < j:  # angular row: (omega_i x omega_j)_{c-3}
                    out[i, a, j] = J6[3 + c1, i] * J6[3 + c2, j] - J6[3 + c2, i] * J6[3 + c1, j]
                else:
                    out[i, a, j] = 0.0
    return out


def _task_jacobian_rate_numpy(J6, dq, axes):
    partials = _task_jacobian_partials_numpy(J6, axes)
    return (dq @ partials.reshape(len(dq), -1)).reshape(partials.shape[1:])


@kernel(_task_jacobian_rate_numpy)
def task_jacobian_rate(J6, dq, axes):
    """J' along q' (m x n, task rows):
    v'_j = (sum_{k<=j} q'_k omega_k) x v_j + omega_j x sum_{k>j} q'_k v_k
    for a linear row, omega'_j = (sum_{k<=j} q'_k omega_k) x omega_j for an angular row."""
    n = J6.shape[1]
    m = axes.shape[0]
    out = np.empty((m, n))
    v_after = np.zeros((3, n))  # sum_{k>j} q'_k v_k, accumulated backwards
    for j in range(n - 2, -1, -1):
        for c in range(3):
            v_after[c, j] = v_after[c, j + 1] + dq[j + 1] * J6[c, j + 1]
    w_upto = np.zeros(3)  # sum_{k<=j} q'_k omega_k
    for j in range(n):
        for c in range(3):
            w_upto[c] += dq[j] * J6[3 + c, j]
        for a in range(m):
            c = axes[a]
            c1, c2 = (c + 1) % 3, (c + 2) % 3
            if c < 3:
                out[a, j] = (
                    w_upto[c1] * J6[c2, j] - w_upto[c2] * J6[c1, j]
                    + J6[3 + c1, j] * v_after[c2, j] - J6[3 + c2, j] * v_after[c1, j]
                )
            else:  # omega'_j = (sum_{k<=j} q'_k omega_k) x omega_j
                out[a, j] = w_upto[c1] * J6[3 + c2, j] - w_upto[c2] * J6[3 + c1, j]
    return out


def _manipulability_gradient_numpy(J6, axes, J_pinv, m_value):
    partials = _task_jacobian_partials_numpy(J6, axes)
    return m_value * np.einsum("iab,ba->i", partials, J_pinv)


@kernel(_manipulability_gradient_numpy)
def manipulability_gradient(J6, axes, J_pinv, m_value):
    """grad m from d m/d q_i = m tr(dJ/dq_i J^+) (d det A = det A tr(A^-1 dA), A = J J^T)."""
    partials = task_jacobian_partials(J6, axes)
    n, m = J_pinv.shape
    g = np.empty(n)
    for i in range(n):
        trace = 0.0
        for a in range(m):
            for j in range(n):
                trace += partials[i, a, j] * J_pinv[j, a]
        g[i] = m_value * trace
    return g
