"""Cost of the datapaths: multipliers (by construction), cycles per vector and
latency measured in simulation on the batch path, and the ECP5 synthesis figures."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.fixed import quantize
from ..model.spec import Spec
from ..rtl import run_batch
from ..synth import SynthResult, synthesize_all
from ..variants import Variant, get_variant
from .sweep import VectorSet


@dataclass
class Measured:
    variant: str
    vectors: int  # pushed through the RTL, each checked against the model
    cycles_per_vector: float
    latency: int  # cycles from acceptance to the output handshake, at full rate
    sim: str


def measure(variant: Variant, spec: Spec, vs: VectorSet, sim: str = "verilator") -> Measured:
    """Full-rate batch run: every output checked against the model (raises otherwise)."""
    a_q, n_q = quantize(vs.a, spec), quantize(vs.n, spec)
    if variant.family == "tbn":
        blocks = [a_q, quantize(vs.t, spec), quantize(vs.b, spec), n_q]
    elif variant.family == "robust":
        blocks = [a_q, n_q, np.zeros((len(a_q), 1), dtype=np.int64)]
    else:
        blocks = [a_q, n_q]
    res = run_batch(blocks, variant, spec, sim=sim, jobs=1, chunk=1 << 20)
    return Measured(variant.name, len(a_q), res.cycles / len(a_q), res.latency, sim)


def synthesis(names: list[str], specs: list[Spec], log=None) -> dict[tuple[str, str], SynthResult]:
    """Every design of ``names`` at every spec (cached); ``log`` gets a line as each starts and ends."""
    out = {}
    for spec in specs:
        for r in synthesize_all(names, spec, log=log):
            out[(r.variant, spec.tag)] = r
    return out


def variants(names: list[str]) -> list[Variant]:
    return [get_variant(n) for n in names]


def pareto(points: np.ndarray) -> np.ndarray:
    """Boolean mask of the rows not dominated (all columns: smaller is better)."""
    n = len(points)
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        others = np.delete(points, i, axis=0)
        dominated = ((others <= points[i]).all(1) & (others < points[i]).any(1)).any()
        keep[i] = not dominated
    return keep
