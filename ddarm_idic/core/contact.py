"""Environment (section 5): a frictionless wall with a linear spring contact, f_x = K_e dx.

Two contact objects, both frictionless linear springs (no damping, paper section 5):

* :class:`Wall`, the paper's planar special case: a line in the task coordinates
  (``normal . x <= position`` free), used by the planar scenario unchanged.
* :class:`ContactPlane`: a plane through a point with a unit normal in the base frame,
  pressed by the end-effector origin; any arm, any task.

The simulator asks a contact object for ``rows`` (the wrench rows its force acts on:
None for the task's, as :class:`Wall`) and ``force(x)`` with x the end-effector origin
on those rows; it applies -J_rows^T f to the arm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Wall:
    """Half-space {x : normal . x <= position} is free; beyond it the wall pushes back.

    :meth:`force` returns f, the force the end-effector exerts **on the
    environment** (eq. 3): K_e * penetration along +normal.  The environment
    pushes the arm with -f.  No friction, no damping (paper section 5).
    """

    position: float = 0.65
    stiffness: float = 200_000.0
    normal: tuple = (1.0, 0.0)

    def __post_init__(self):
        if not (np.isfinite(self.stiffness) and self.stiffness >= 0.0):
            raise ValueError(f"wall stiffness must be >= 0, got {self.stiffness}")
        if not np.isfinite(self.position):
            raise ValueError(f"wall position must be finite, got {self.position}")
        if not np.isclose(np.linalg.norm(self.normal), 1.0):
            raise ValueError(f"wall normal must be a unit vector, got {self.normal}")

    def penetration(self, x: np.ndarray) -> float:
        """How far x is behind the wall surface (0 when free)."""
        return max(0.0, float(np.dot(self.normal, x[: len(self.normal)])) - self.position)

    def force(self, x: np.ndarray) -> np.ndarray:
        """f = K_e * penetration * normal, the force on the environment."""
        return self.stiffness * self.penetration(x) * np.asarray(self.normal, dtype=float)

    # rows of the end-effector twist/wrench the wall acts on: None = the arm's task axes
    # (the wall's coordinates are the task's, x[:len(normal)], as in the paper's planar scenario)
    rows = None


@dataclass(frozen=True)
class ContactPlane:
    """A frictionless plane through ``point`` with unit ``normal`` (base frame, 3-D) pressed by
    the end-effector frame's origin p: free where normal . (p - point) <= 0; beyond it a
    linear spring, f = K_e * penetration * normal (the force on the environment, eq. 3).

    Any arm, any task: the force acts on the origin's position (rows 0-2 of the wrench), so
    the arm feels -J_v^T f whatever the controller's task rows are.  The wall of the paper,
    x = 0.65 m, is ContactPlane(point=(0.65, 0, 0), normal=(1, 0, 0)).
    """

    point: tuple = (0.65, 0.0, 0.0)
    normal: tuple = (1.0, 0.0, 0.0)
    stiffness: float = 200_000.0
    rows = (0, 1, 2)  # class attribute: the position rows of the wrench

    def __post_init__(self):
        point = np.asarray(self.point, dtype=float)
        normal = np.asarray(self.normal, dtype=float)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            raise ValueError(f"contact plane point must be three finite numbers, got {self.point}")
        if (normal.shape != (3,) or not np.all(np.isfinite(normal))
                or not np.isclose(np.linalg.norm(normal), 1.0)):
            raise ValueError(f"contact plane normal must be a unit 3-vector, got {self.normal}")
        if not (np.isfinite(self.stiffness) and self.stiffness >= 0.0):
            raise ValueError(f"contact stiffness must be >= 0, got {self.stiffness}")
        object.__setattr__(self, "_point", point)
        object.__setattr__(self, "_normal", normal)

    @classmethod
    def through(cls, point, normal, stiffness: float = 200_000.0) -> "ContactPlane":
        """The plane through ``point`` with the direction ``normal`` (normalised here)."""
        normal = np.asarray(normal, dtype=float)
        return cls(tuple(map(float, point)), tuple(map(float, normal / np.linalg.norm(normal))),
                   float(stiffness))

    def penetration(self, p: np.ndarray) -> float:
        """How far p is beyond the plane along the normal (0 when free)."""
        return max(0.0, float(self._normal @ (np.asarray(p, dtype=float)[:3] - self._point)))

    def force(self, p: np.ndarray) -> np.ndarray:
        """f = K_e * penetration * normal (3), the force on the environment at the origin p."""
        return self.stiffness * self.penetration(p) * self._normal

    def signed_distance(self, p: np.ndarray) -> float:
        """normal . (p - point): negative on the free side."""
        return float(self._normal @ (np.asarray(p, dtype=float)[:3] - self._point))
