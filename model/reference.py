"""The references every accuracy figure in tanspace is measured against, and the targets.

The exact transform: A in the tangent frame that formula (9) implies for the unit
normal N/|N| (model/f9.py's implied_frame: exact for lat-long spheres and walls,
method.md), |A| kept. Float64; NaN where that frame is undefined (Nx = Nz = 0, or
N = 0). Its own rounding is at most about 30 u |A| (u = 2**-53) per component, up to
the pole: every rounding of N/|N|, T and B is relative to its component (T and B divide
by c without cancelling, so the frame's azimuth keeps its accuracy), and the frame is
applied as a TBN product (the TBN terms of model/bounds.py's f9_tbn_float_gap). That is
about 2e-13 degrees, against the thousandths of a degree and more the figures report.
"""

from __future__ import annotations

import numpy as np

from .f9 import implied_frame
from .tbn import tbn_float

#: the robust design's target at the default formats: max angle in degrees against the
#: exact transform of the same (quantised) inputs, over the whole sphere, the pole included
TARGET_DEG = 0.02


def exact_transform(a: np.ndarray, n: np.ndarray) -> np.ndarray:
    """A' (M, 3) float64: A in the frame formula (9) implies for N/|N|, with |A| kept."""
    a = np.asarray(a, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    unit = n / np.where(norm > 0, norm, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        t, b = implied_frame(unit)
        return tbn_float(a, t, b, unit) * np.linalg.norm(a, axis=1, keepdims=True)
