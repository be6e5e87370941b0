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


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u x v per row, (M, 3): np.cross's arithmetic without its axis handling (half
    the time on (M, 3) rows)."""
    out = np.empty(np.broadcast_shapes(u.shape, v.shape), dtype=np.result_type(u, v))
    np.subtract(u[:, 1] * v[:, 2], u[:, 2] * v[:, 1], out=out[:, 0])
    np.subtract(u[:, 2] * v[:, 0], u[:, 0] * v[:, 2], out=out[:, 1])
    np.subtract(u[:, 0] * v[:, 1], u[:, 1] * v[:, 0], out=out[:, 2])
    return out
