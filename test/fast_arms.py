"""Arms of other sizes for the tests of the fast tick (imported by test_fast_*.py).

``planar4``: four revolute joints about z, task (x, y): n = 4, m = 2, r = 2.
``spatial6``: six joints about or along differing axes (z, y, y, an unaligned axis, a
prismatic joint along x, x), task axes chosen by the caller: n = 6, m = 2 or 3.
"""

from __future__ import annotations

import numpy as np

from ddarm_idic.core.kinematics import jacobian
from ddarm_idic.core.model import load_arm_model

# (type, axis, origin of the joint in the parent link, link mass, link length along x)
PLANAR4 = [("revolute", (0, 0, 1), (0.0, 0, 0), 4.0, 0.30)] + [
    ("revolute", (0, 0, 1), (length, 0, 0), mass, next_length)
    for length, mass, next_length in ((0.30, 3.0, 0.25), (0.25, 2.0, 0.20), (0.20, 1.0, 0.15))
]
SPATIAL6 = [
    ("revolute", (0, 0, 1), (0.0, 0.0, 0.10), 5.0, 0.30),
    ("revolute", (0, 1, 0), (0.30, 0.0, 0.05), 4.0, 0.30),
    ("revolute", (0, 1, 0), (0.30, 0.02, 0.0), 3.0, 0.25),
    ("revolute", (0.6, 0.0, 0.8), (0.25, 0.0, 0.0), 2.0, 0.20),
    ("prismatic", (1, 0, 0), (0.20, 0.0, 0.03), 1.5, 0.15),
    ("revolute", (1, 0, 0), (0.15, 0.0, 0.0), 1.0, 0.10),
]


def chain_urdf(joints, name="chain") -> str:
    """URDF text of a serial chain; every link is a rod along its x axis, the tool at its end."""
    parts = ['<?xml version="1.0"?>', f'<robot name="{name}">', '<link name="base_link"/>']
    parent = "base_link"
    for i, (kind, axis, origin, mass, length) in enumerate(joints, start=1):
        limits = 'lower="-0.5" upper="0.5"' if kind == "prismatic" else 'lower="-3.14" upper="3.14"'
        inertia = mass * length**2 / 12 + 1e-3
        parts += [
            f'<joint name="joint{i}" type="{kind}"><parent link="{parent}"/><child link="link{i}"/>'
            f'<origin xyz="{" ".join(map(str, origin))}" rpy="0 0 0"/>'
            f'<axis xyz="{" ".join(map(str, axis))}"/>'
            f'<limit {limits} effort="100" velocity="10"/></joint>',
            f'<link name="link{i}"><inertial><origin xyz="{length / 2} 0 0" rpy="0 0 0"/>'
            f'<mass value="{mass}"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="{inertia}" iyz="0" '
            f'izz="{inertia}"/></inertial></link>',
        ]
        parent = f"link{i}"
    parts += [
        f'<joint name="ee_fixed" type="fixed"><parent link="{parent}"/><child link="ee_link"/>'
        f'<origin xyz="{joints[-1][4]} 0 0" rpy="0 0 0"/></joint>',
        '<link name="ee_link"/>',
        "</robot>",
    ]
    return "\n".join(parts)


def load_chain(tmp_dir, joints, task_axes=("x", "y"), name="chain"):
    path = tmp_dir / f"{name}.urdf"
    path.write_text(chain_urdf(joints, name))
    return load_arm_model(path, task_axes=task_axes)


def well_conditioned_states(arm, count, seed, min_sigma=0.05, speed=1.5):
    """(q, q') pairs away from singularities (smallest singular value of J above min_sigma)."""
    rng = np.random.default_rng(seed)
    states = []
    while len(states) < count:
        q = rng.uniform(-np.pi, np.pi, arm.n)
        if np.linalg.svd(jacobian(arm, q), compute_uv=False)[-1] > min_sigma:
            states.append((q, rng.normal(scale=speed, size=arm.n)))
    return states
