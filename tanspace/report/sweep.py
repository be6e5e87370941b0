"""Accuracy of every design over the format sweep, on fixed vector sets.

A *design* is a bit-exact model family: ``f9`` (the fig2, fig2_ii2 and pipe
datapaths compute one function), ``tbn``, and later ``robust``. Its accuracy
depends only on the spec, so it is swept with the NumPy model; the RTL is held
to the same model bit for bit (the regression, and :mod:`tanspace.report.cost`
on the report's own vectors).

Reference: the exact tangent-space transform of the *unquantised* float
vectors, i.e. float TBN with the frame formula (9) implies for N/|N|: the error
a user sees, input quantisation included. Angles in degrees.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.f9 import implied_frame
from ..model.f9_fixed import f9_fixed
from ..model.fixed import dequantize, quantize
from ..model.metrics import angle_deg, summarize
from ..model.spec import Spec
from ..model.tbn import tbn_fixed, tbn_float
from ..vectorsets import pairs

DESIGNS = ("f9", "tbn")
THRESHOLDS = (0.9, 0.99, 0.999)  # |Ny| limits of the "away from the pole" maxima


@dataclass
class VectorSet:
    name: str
    a: np.ndarray
    n: np.ndarray  # as the datapath receives it (maybe not unit)
    ref: np.ndarray  # exact transform of (a, n / |n|)
    t: np.ndarray  # implied frame of n / |n| (the TBN baseline's T, B)
    b: np.ndarray

    @property
    def ny(self) -> np.ndarray:
        return self.n[:, 1] / np.linalg.norm(self.n, axis=1)


def make_set(name: str, m: int, seed: int) -> VectorSet:
    a, n = pairs(name, m, seed)
    unit = n / np.linalg.norm(n, axis=1, keepdims=True)
    keep = np.hypot(unit[:, 0], unit[:, 2]) > 0  # the exact pole has no frame to compare against
    a, n, unit = a[keep], n[keep], unit[keep]
    t, b = implied_frame(unit)
    return VectorSet(name, a, n, tbn_float(a, t, b, unit), t, b)


def vector_sets(quick: bool) -> dict[str, VectorSet]:
    """Uniform sphere (1e6), crowded at the pole (1e5), 8-bit normals (1e5),
    |N| in [0.9, 1.1] (1e5); a hundredth of that in the quick form."""
    scale = 100 if quick else 1
    sizes = {"sphere": 1_000_000, "pole": 100_000, "n8": 100_000, "nonunit": 100_000}
    return {k: make_set(k, m // scale, seed=100 + i) for i, (k, m) in enumerate(sizes.items())}


def design_output(design: str, vs: VectorSet, spec: Spec) -> np.ndarray:
    """The design's A' (float, dequantised) for a vector set at ``spec``."""
    a_q, n_q = quantize(vs.a, spec, "A"), quantize(vs.n, spec, "N")
    if design == "f9":
        out = f9_fixed(a_q, n_q, spec)
    elif design == "tbn":
        out = tbn_fixed(a_q, quantize(vs.t, spec, "T"), quantize(vs.b, spec, "B"), n_q, spec)
    else:
        raise ValueError(f"design {design!r}: expected one of {DESIGNS}")
    return dequantize(out, spec.frac_bits)


@dataclass
class Accuracy:
    design: str
    spec: Spec
    stats: dict[str, dict[str, float]] = field(default_factory=dict)  # set -> mean/p99/p999/max
    away: dict[str, float] = field(default_factory=dict)  # set -> max angle for |Ny| < 0.999
    below: dict[str, dict[float, float]] = field(default_factory=dict)  # set -> {t: max angle for |Ny| < t}
    render: dict[str, float] = field(default_factory=dict)


def accuracy(design: str, spec: Spec, sets: dict[str, VectorSet]) -> Accuracy:
    acc = Accuracy(design, spec)
    for name, vs in sets.items():
        ang = angle_deg(design_output(design, vs, spec), vs.ref)
        acc.stats[name] = summarize(ang)
        acc.below[name] = {}
        for t in THRESHOLDS:
            sel = np.abs(vs.ny) < t
            acc.below[name][t] = float(np.nanmax(ang[sel])) if sel.any() else float("nan")
        acc.away[name] = acc.below[name][0.999]
    return acc


def ny_profile(design: str, spec: Spec, sets: dict[str, VectorSet], edges: np.ndarray) -> np.ndarray:
    """Max angle per bin of 1 - |Ny| (``edges`` ascending), over the sphere and pole sets."""
    gaps, angs = [], []
    for name in ("sphere", "pole"):
        vs = sets[name]
        angs.append(angle_deg(design_output(design, vs, spec), vs.ref))
        gaps.append(1.0 - np.abs(vs.ny))
    gap, ang = np.concatenate(gaps), np.concatenate(angs)
    idx = np.digitize(gap, edges) - 1
    out = np.full(len(edges) - 1, np.nan)
    for i in range(len(edges) - 1):
        sel = idx == i
        if sel.any():
            out[i] = np.nanmax(ang[sel])
    return out
