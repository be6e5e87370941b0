"""Cost of the datapaths: multipliers (by construction), cycles per vector and
latency measured in simulation on the batch path, and the ECP5 synthesis figures."""

from __future__ import annotations

import numpy as np

from tanspace.model.spec import DEFAULT, Spec
from tanspace.registry import Design
from tanspace.report.data import Measured
from tanspace.report.sweep import VectorSet
from tanspace.sim.batch import BatchSim
from tanspace.synth.ecp5 import FACES, SynthResult, synthesize_all


def measure(variant: Design, spec: Spec, vs: VectorSet, sim: str = "verilator") -> Measured:
    """Full-rate batch run: every output checked against the model (raises otherwise)."""
    m = len(vs.a)
    vectors = variant.blocks_of(spec, A=vs.a, N=vs.n, T=vs.t, B=vs.b)
    res = BatchSim(variant, spec, sim).run(vectors, jobs=1, chunk=1 << 20)
    return Measured(variant.name, m, res.cycles / m, res.latency, sim)


def axis_synthesis(names: list[str], log=None, scheduler: str | None = None) -> dict[str, dict[str, SynthResult]]:
    """Every core of ``names`` on its own ports and behind its AXI4-Stream face
    (hdl/ts_axis.v, with the sideband tanspace.synth.ecp5.AXIS_SIDEBAND) at the default
    formats, from the same sources (cached): ``{core: {"core": ..., "axis": ...}}``."""
    out: dict[str, dict[str, SynthResult]] = {n: {} for n in names}
    for face in FACES:
        for r in synthesize_all(names, DEFAULT, log=log, face=face, scheduler=scheduler):
            out[r.variant][face] = r
    return out


def pareto(points: np.ndarray) -> np.ndarray:
    """Boolean mask of the rows not dominated (all columns: smaller is better)."""
    n = len(points)
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        others = np.delete(points, i, axis=0)
        dominated = ((others <= points[i]).all(1) & (others < points[i]).any(1)).any()
        keep[i] = not dominated
    return keep
