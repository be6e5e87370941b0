"""The report's data model: everything one ``make report`` run measured, written as
one JSON file (``renders/report/data.json``). Measuring writes it
(tanspace.report.measure); the plots, the tables, the conclusions and ``make docs``
read it and nothing else, so a figure in the README is the figure of the report.

Angles are in degrees, Fmax in MHz, throughput in Mvectors/s. Synthesis results and
accuracy rows are keyed by design name and :class:`Spec`, never by a tag string.
Non-finite floats are written as ``null`` (strict JSON) and read back as None, which
the tables print as "-" (a render's PSNR of None: identical images, "inf").
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from tanspace.model.spec import DEFAULT, Spec
from tanspace.report.sweep import Accuracy
from tanspace.synth.cmos import GateCount
from tanspace.synth.ecp5 import SynthResult

SCHEMA = 1  # bump when the layout changes: docs refuse a data file of another schema


@dataclass
class Plan:
    """What a report form measures."""

    widths: tuple[int, ...]
    rom_bits: tuple[int, ...]
    samples: tuple[str, ...]
    robust_bits: tuple[int, ...]
    synth_widths: tuple[int, ...]
    synth: bool
    sim_speed_vectors: int
    render_size: tuple[int, int]
    map_size: tuple[int, int]
    # the simulator of the RTL runs
    sim: str = "verilator"
    # the unique-UV atlases' texels a side (None: the charting's own density, tanspace.mesh.atlas)
    atlas_size: int | None = None

    @classmethod
    def from_json(cls, d: dict) -> Plan:
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


@dataclass
class Measured:
    """One core's full-rate run on the batch path."""

    variant: str
    vectors: int  # pushed through the RTL, each checked against the model
    cycles_per_vector: float
    latency: int  # cycles from acceptance to the output handshake, at full rate
    sim: str


@dataclass
class ReportData:
    form: str  # "quick", "default" or "long"
    written: str  # UTC, "%Y-%m-%d %H:%M UTC"
    seconds: float  # the whole run
    cpus: int
    plan: Plan
    sets: dict[str, int]  # vector set name -> vectors, in the report's order
    sphere_share_below: dict[float, float]  # fraction of the uniform sphere set with |Ny| < t
    quantisation_only_deg: float  # pole set: exact transform of the W=16 inputs against the float ones
    accuracy: dict[str, list[Accuracy]]  # design family (and ny_limit) -> one row per spec
    measured: dict[str, Measured]  # core -> its batch run at the default formats
    synth: dict[tuple[str, Spec], SynthResult]
    swap_cells: dict[str, int]  # cells of f9_axis_swap on its own
    renders: dict[tuple[str, str], dict]  # (core, scene) -> render stats (stats.json's keys)
    speeds: list[tuple[str, float]]  # simulation path -> vectors/s
    ny_edges: list[float]  # bins of 1 - |Ny|
    ny_profiles: dict[str, list[float]]  # label -> max angle per bin (NaN: empty bin)
    meshes: list[dict] = field(default_factory=list)  # per test mesh: tanspace.report.meshes.measure_meshes
    gates: dict[str, GateCount] = field(default_factory=dict)  # core -> generic CMOS gates at the default formats
    meshes_written: str = ""  # when the mesh part was measured, if after the rest (sweep --update-meshes)
    # core -> {"core": on its own ports, "axis": behind its AXI face}, one run, default formats
    axis_synth: dict[str, dict[str, SynthResult]] = field(default_factory=dict)
    # per (scene, budget): tanspace fit's data with its render check (tanspace.report.fits)
    fits: list[dict] = field(default_factory=list)
    fits_written: str = ""  # when the fit part was measured, if after the rest (sweep --update-fit)

    # ---- lookups ----------------------------------------------------------------------------------
    def find(self, design: str, **kw) -> Accuracy | None:
        """The first accuracy row of ``design`` whose spec has every ``kw`` value."""
        for a in self.accuracy.get(design, []):
            if all(getattr(a.spec, k) == v for k, v in kw.items()):
                return a
        return None

    def default_of(self, design: str) -> Accuracy | None:
        """The design at the default formats."""
        return self.find(
            design,
            width=DEFAULT.width,
            rom_addr_bits=DEFAULT.rom_addr_bits,
            rom_sample=DEFAULT.rom_sample,
            robust_rsqrt_addr_bits=DEFAULT.robust_rsqrt_addr_bits,
        )

    def synth_at(self, name: str, spec: Spec = DEFAULT) -> SynthResult | None:
        return self.synth.get((name, spec))

    # ---- the file ----------------------------------------------------------------------------------
    def to_json(self) -> dict:
        return {
            "schema": SCHEMA,
            "form": self.form,
            "written": self.written,
            "seconds": self.seconds,
            "cpus": self.cpus,
            "plan": asdict(self.plan),
            "sets": self.sets,
            "sphere_share_below": {str(t): v for t, v in self.sphere_share_below.items()},
            "quantisation_only_deg": self.quantisation_only_deg,
            "accuracy": {d: [a.to_json() for a in rows] for d, rows in self.accuracy.items()},
            "measured": {k: asdict(m) for k, m in self.measured.items()},
            "synth": [
                {"design": name, "spec": spec.as_dict(), "result": r.to_json()}
                for (name, spec), r in self.synth.items()
            ],
            "swap_cells": self.swap_cells,
            "renders": [{"variant": v, "scene": s, "stats": st} for (v, s), st in self.renders.items()],
            "speeds": [list(x) for x in self.speeds],
            "ny_edges": self.ny_edges,
            "ny_profiles": self.ny_profiles,
            "meshes": self.meshes,
            "gates": {k: g.to_json() for k, g in self.gates.items()},
            "meshes_written": self.meshes_written,
            "axis_synth": {k: {f: r.to_json() for f, r in by.items()} for k, by in self.axis_synth.items()},
            "fits": self.fits,
            "fits_written": self.fits_written,
        }

    @classmethod
    def from_json(cls, d: dict) -> ReportData:
        if d.get("schema") != SCHEMA:
            raise ValueError(f"report data schema {d.get('schema')!r}: expected {SCHEMA} (run `make report` again)")
        return cls(
            form=d["form"],
            written=d["written"],
            seconds=d["seconds"],
            cpus=d["cpus"],
            plan=Plan.from_json(d["plan"]),
            sets=d["sets"],
            sphere_share_below={float(t): v for t, v in d["sphere_share_below"].items()},
            quantisation_only_deg=d["quantisation_only_deg"],
            accuracy={k: [Accuracy.from_json(a) for a in rows] for k, rows in d["accuracy"].items()},
            measured={k: Measured(**m) for k, m in d["measured"].items()},
            synth={(e["design"], Spec(**e["spec"])): SynthResult.from_json(e["result"]) for e in d["synth"]},
            swap_cells=d["swap_cells"],
            renders={(e["variant"], e["scene"]): e["stats"] for e in d["renders"]},
            speeds=[(name, rate) for name, rate in d["speeds"]],
            ny_edges=d["ny_edges"],
            ny_profiles=d["ny_profiles"],
            meshes=d.get("meshes", []),  # absent from data written before the mesh section
            gates={k: GateCount.from_json(g) for k, g in d.get("gates", {}).items()},
            meshes_written=d.get("meshes_written", ""),
            # absent from data written before the AXI face
            fits=d.get("fits", []),  # absent from data written before the fit section
            fits_written=d.get("fits_written", ""),
            axis_synth={
                k: {f: SynthResult.from_json(r) for f, r in by.items()} for k, by in d.get("axis_synth", {}).items()
            },
        )

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(json.dumps(_strict(self.to_json()), indent=1, allow_nan=False) + "\n")
        tmp.replace(path)

    @classmethod
    def load(cls, path: Path) -> ReportData:
        """Raises FileNotFoundError, or ValueError naming the file for a bad one."""
        try:
            return cls.from_json(json.loads(path.read_text()))
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{path}: not a report data file of this version ({exc})") from None


def _strict(x):
    """NaN and inf as null: strict JSON."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _strict(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_strict(v) for v in x]
    return x
