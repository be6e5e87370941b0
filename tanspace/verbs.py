"""Every ``tanspace`` verb, in one table: its name, the module that holds its options
(``add_arguments(parser)``) and its run (``run(args) -> int``, an exit code of
tanspace.exits), and a line of help. Adding a verb is a module with those two
functions and a row here; ``tanspace --help`` lists the rows, the README's map too."""

from __future__ import annotations

import argparse
import importlib
from dataclasses import dataclass
from types import ModuleType


@dataclass(frozen=True)
class Verb:
    name: str
    module: str  # defines add_arguments(parser) and run(args) -> int
    help: str
    make: str = ""  # the make target that runs it, if one does

    def load(self) -> ModuleType:
        return importlib.import_module(self.module)

    def add_to(self, sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
        """The verb's parser under ``sub``, its options added and its run set as ``func``."""
        mod = self.load()
        p = sub.add_parser(self.name, help=self.help, description=self.help)
        mod.add_arguments(p)
        p.set_defaults(func=mod.run)
        return p


VERBS: tuple[Verb, ...] = (
    Verb("quickstart", "tanspace.cli.quickstart", "the built-in map through two cores, and a re-baked mesh", "render"),
    Verb("render", "tanspace.cli.render", "render normal-mapped scenes through the RTL, with references"),
    Verb("fit", "tanspace.cli.fit", "the cheapest core and format that draw a scene within an output budget"),
    Verb("vectors", "tanspace.cli.vectors", "transform a .npy file of vectors through a model or the RTL"),
    Verb("rebake", "tanspace.cli.rebake", "re-bake a mesh's normal maps into formula (9)'s frame"),
    Verb("frames", "tanspace.cli.frames", "write a mesh's tangent frames per face corner (MikkTSpace), .npz or .json"),
    Verb("meshes", "tanspace.cli.meshes", "write the project's generated test meshes (OBJ, glTF) and their maps"),
    Verb("sweep", "tanspace.cli.sweep", "the speed-against-error sweep: <out>/report.md and its plots", "report"),
    Verb("bounds", "tanspace.cli.bounds", "print the derived error bounds per abs(Ny) band"),
    Verb("rom", "tanspace.cli.rom", "write the ROM images of a format set"),
    Verb("sim", "tanspace.sim.build", "one cocotb testbench (SIM, VARIANT, SPEC, SEED, WAVES, TESTCASE)", "sim"),
    Verb("cov", "tanspace.sim.coverage", "Verilator line/toggle coverage and the bench's bins", "cov"),
    Verb("coverage-merge", "tanspace.sim.coverage_merge", "merge the functional coverage of build folders"),
    Verb("check", "tanspace.check", "before a commit: lint, the model tests, the touched cores' benches", "check"),
    Verb("lint", "tanspace.sim.lint", "Verilator --lint-only -Wall over every core, then ruff", "lint"),
    Verb("synth", "tanspace.synth.ecp5", "ECP5 synthesis and place-and-route over the seeds", "synth"),
    Verb("gates", "tanspace.synth.cmos", "every core in generic CMOS gates", "synth"),
    Verb("gate", "tanspace.synth.gate", "the synthesised netlists against the model", "gate"),
    Verb("formal", "tanspace.formal", "the stream contract, rate, latency and sideband proofs", "formal"),
    Verb("mutants", "tanspace.mutants", "mutation testing", "mutants"),
    Verb("docs", "tanspace.report.docs", "refresh the README's generated blocks and docs/", "docs"),
)
