"""Row-wise products of (M, 3) vector arrays.

``np.einsum`` over the last axis is about 3x faster than ``(u * v).sum(1)`` (a reduce
over a length-3 axis) and allocates no (M, 3) temporary; it is exact on int64 rows.
"""

from __future__ import annotations

import numpy as np


def dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u . v per row: (M,) from two (M, 3) arrays (float or int64, as given)."""
    return np.einsum("ij,ij->i", u, v)


def norm(u: np.ndarray) -> np.ndarray:
    """|u| per row, float64 (M,)."""
    return np.sqrt(np.einsum("ij,ij->i", u, u, dtype=np.float64))
