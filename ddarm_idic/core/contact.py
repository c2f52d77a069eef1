"""Environment (section 5): a frictionless wall with a linear spring contact, f_x = K_e dx."""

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
