"""Accuracy of every design over the format sweep, on fixed vector sets.

A *design* here is an accuracy family of the registry (the cores of one family
compute one function: tanspace.registry.families), and one float reference
design, :data:`NY_LIMIT`: formula (9) with the *exact* A_R(Ny) in
float64 on the same W-bit inputs, the best any ROM indexed by Ny (uniform or
not) could do. Accuracy depends only on the spec, so it is swept with the
NumPy models; the RTL is held to the same models bit for bit (the regression,
and :mod:`tanspace.report.cost` on the report's own vectors).

Two references, both the exact tangent-space transform (float TBN with the
frame formula (9) implies for N/|N|), angles in degrees:

* ``stats``: of the unquantised float vectors: the error a user sees, input
  quantisation included (near the pole the frame turns by about one LSB / c, so
  no W-bit datapath can be exact there);
* ``stats_q``: of the quantised vectors the datapath receives (for TBN: its
  quantised A, T, B, N): the datapath's own error (the robust design's 0.02
  degree target is stated against this).

Non-finite outputs (only the float ``ny_limit``, where |Ny_q| >= 1) are left out
of the summaries and counted (``nan``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tanspace.model.f9 import f9_float, implied_frame
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.metrics import angle_deg, summarize
from tanspace.model.reference import exact_transform
from tanspace.model.spec import Spec
from tanspace.model.tbn import tbn_float
from tanspace.model.vectorsets import pairs
from tanspace.registry import families, family_design

#: the vector sets' names, the keys of every figure of an :class:`Accuracy` ("sphere"
#: is the set of directions uniform on the sphere, not the render scene of that name)
UNIFORM, POLE, N8, NONUNIT = "sphere", "pole", "n8", "nonunit"
#: the float reference design: formula (9) with the exact A_R(Ny)
NY_LIMIT = "ny_limit"
#: what the sweep measures: every accuracy family, and the float limit
SWEEP_FAMILIES = (*families(), NY_LIMIT)
THRESHOLDS = (0.9, 0.99, 0.999)  # |Ny| limits of the "away from the pole" maxima


exact = exact_transform  # the reference of every accuracy figure (model/reference.py)


@dataclass
class VectorSet:
    name: str
    a: np.ndarray
    n: np.ndarray  # as the datapath receives it (maybe not unit)
    ref: np.ndarray  # exact transform of (a, n / |n|)
    t: np.ndarray  # implied frame of n / |n| (the TBN baseline's T, B)
    b: np.ndarray
    _qref: dict = field(default_factory=dict)

    @property
    def ny(self) -> np.ndarray:
        return self.n[:, 1] / np.linalg.norm(self.n, axis=1)

    def quantised(self, spec: Spec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A_q, N_q, exact transform of the quantised vectors), cached per width."""
        if spec.width not in self._qref:
            a_q, n_q = quantize(self.a, spec, "A"), quantize(self.n, spec, "N")
            ad, nd = dequantize(a_q, spec.frac_bits), dequantize(n_q, spec.frac_bits)
            ok = np.linalg.norm(nd, axis=1) > 0
            ok &= np.hypot(nd[:, 0], nd[:, 2]) > 0  # the exact pole has no frame to compare against
            ref = np.full_like(ad, np.nan)
            ref[ok] = exact(ad[ok], nd[ok])
            self._qref[spec.width] = (a_q, n_q, ref)
        return self._qref[spec.width]


def make_set(name: str, m: int, seed: int) -> VectorSet:
    a, n = pairs(name, m, seed)
    unit = n / np.linalg.norm(n, axis=1, keepdims=True)
    keep = np.hypot(unit[:, 0], unit[:, 2]) > 0  # the exact pole has no frame to compare against
    a, n, unit = a[keep], n[keep], unit[keep]
    t, b = implied_frame(unit)
    return VectorSet(name, a, n, tbn_float(a, t, b, unit), t, b)


def vector_sets(quick: bool) -> dict[str, VectorSet]:
    """Uniform sphere (1e6), crowded at the pole (1e6), 8-bit normals (1e5),
    |N| in [0.9, 1.1] (1e5); a hundredth of that in the quick form."""
    scale = 100 if quick else 1
    sizes = {UNIFORM: 1_000_000, POLE: 1_000_000, N8: 100_000, NONUNIT: 100_000}
    return {k: make_set(k, m // scale, seed=100 + i) for i, (k, m) in enumerate(sizes.items())}


def design_reference_q(design: str, vs: VectorSet, spec: Spec) -> np.ndarray:
    """The exact result for the inputs the design receives: for TBN its quantised
    A, T, B, N (T and B carry the frame); for the others the quantised A, N."""
    if design == NY_LIMIT or "T" not in family_design(design).blocks:
        return vs.quantised(spec)[2]
    a_q, n_q, _ = vs.quantised(spec)
    d = lambda x: dequantize(x, spec.frac_bits)  # noqa: E731
    t_q, b_q = quantize(vs.t, spec, "T"), quantize(vs.b, spec, "B")
    return tbn_float(d(a_q), d(t_q), d(b_q), d(n_q)) * np.linalg.norm(d(a_q), axis=1, keepdims=True)


def design_output(design: str, vs: VectorSet, spec: Spec) -> np.ndarray:
    """The design's A' (float, dequantised) for a vector set at ``spec``: the model of
    the family's core (the registry's), or for :data:`NY_LIMIT` formula (9) in float."""
    a_q, n_q, _ = vs.quantised(spec)
    if design == NY_LIMIT:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return f9_float(dequantize(a_q, spec.frac_bits), dequantize(n_q, spec.frac_bits))
    if design not in SWEEP_FAMILIES:
        raise ValueError(f"design {design!r}: expected one of {SWEEP_FAMILIES}")
    core = family_design(design)
    # the sets hold lat-long normals: the y axis is their pole (axis bit 0, the default)
    vectors = core.blocks_of(spec, A=a_q, N=n_q, T=vs.t, B=vs.b)
    return dequantize(core.outputs(vectors, spec), spec.frac_bits)


@dataclass
class Accuracy:
    design: str
    spec: Spec
    stats: dict[str, dict[str, float]] = field(default_factory=dict)  # set -> mean/p99/p999/max (float ref)
    stats_q: dict[str, dict[str, float]] = field(default_factory=dict)  # against the quantised inputs' exact
    away: dict[str, float] = field(default_factory=dict)  # set -> max angle for |Ny| < 0.999
    below: dict[str, dict[float, float]] = field(default_factory=dict)  # set -> {t: max angle for |Ny| < t}
    render: dict[str, float] = field(default_factory=dict)

    def to_json(self) -> dict:
        return {
            "design": self.design,
            "spec": self.spec.as_dict(),
            "stats": self.stats,
            "stats_q": self.stats_q,
            "away": self.away,
            "below": {k: {str(t): v for t, v in d.items()} for k, d in self.below.items()},
            "render": self.render,
        }

    @classmethod
    def from_json(cls, d: dict) -> Accuracy:
        below = {k: {float(t): v for t, v in b.items()} for k, b in d["below"].items()}
        return cls(d["design"], Spec(**d["spec"]), d["stats"], d["stats_q"], d["away"], below, d["render"])


def accuracy(design: str, spec: Spec, sets: dict[str, VectorSet]) -> Accuracy:
    acc = Accuracy(design, spec)
    for name, vs in sets.items():
        out = design_output(design, vs, spec)
        with np.errstate(invalid="ignore"):
            # non-finite outputs (the Ny limit where 1 - Ny^2 <= 0) count as NaN in the summaries
            ang = angle_deg(out, vs.ref)
            ang_q = angle_deg(out, design_reference_q(design, vs, spec))
        acc.stats[name] = summarize(ang)
        acc.stats_q[name] = summarize(ang_q)
        acc.below[name] = {}
        for t in THRESHOLDS:
            sel = np.abs(vs.ny) < t
            acc.below[name][t] = float(np.nanmax(ang[sel])) if sel.any() else float("nan")
        acc.away[name] = acc.below[name][0.999]
    return acc


def ny_profile(design: str, spec: Spec, sets: dict[str, VectorSet], edges: np.ndarray) -> np.ndarray:
    """Max angle (against the quantised inputs' exact transform) per bin of
    1 - |Ny| (``edges`` ascending), over the sphere and pole sets."""
    gaps, angs = [], []
    for name in (UNIFORM, POLE):
        vs = sets[name]
        out = design_output(design, vs, spec)
        with np.errstate(invalid="ignore"):
            ang = angle_deg(out, design_reference_q(design, vs, spec))
        angs.append(ang)
        gaps.append(1.0 - np.abs(vs.ny))
    gap, ang = np.concatenate(gaps), np.concatenate(angs)
    idx = np.digitize(gap, edges) - 1
    out = np.full(len(edges) - 1, np.nan)
    for i in range(len(edges) - 1):
        sel = idx == i
        if sel.any() and np.isfinite(ang[sel]).any():
            out[i] = np.nanmax(ang[sel])
    return out
