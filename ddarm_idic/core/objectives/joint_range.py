"""A joint's finite range, which the joint objectives read (joints without one take no part).
docs/equations.md.
"""

from __future__ import annotations

from ..small_linalg import jit


@jit
def has_finite_range(lower, upper):
    """True when upper > lower and both are finite (|limit| < 1e10)."""
    return upper > lower and abs(lower) < 1e10 and abs(upper) < 1e10
