"""The report's measuring half: accuracy from the bit-exact models on fixed, seeded
vector sets; cycles and latency from RTL simulation, every RTL output checked
against the model; area and Fmax from Yosys and nextpnr; renders through the RTL;
simulation speeds measured. Returns a :class:`ReportData`; nothing here writes text.

Forms: ``quick`` (the regression's: small sets, two widths, no synthesis),
``default`` (under 20 minutes), ``long`` (every width in synthesis, more ROM sizes).
"""

from __future__ import annotations

import datetime as _dt
import functools
import itertools
import os
import time
import uuid
from collections.abc import Callable
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from tanspace import cluster
from tanspace.maps import default_map
from tanspace.mesh.testmeshes import SHOWCASE
from tanspace.model.fixed import quantize
from tanspace.model.metrics import angle_deg
from tanspace.model.spec import DEFAULT, Spec
from tanspace.registry import CORES, DESIGNS, families, family_design, get_design, role
from tanspace.render import scenes as sc
from tanspace.render.run import model_render, render_scene
from tanspace.render.scenes import MESH_SCENE, REPORT_SCENES, SCENES, Request, scene_for
from tanspace.report.cost import measure as measure_core
from tanspace.report.data import Plan, ReportData
from tanspace.report.meshes import measure_meshes, mesh_scene
from tanspace.report.sweep import NY_LIMIT, POLE, UNIFORM, Accuracy, VectorSet, accuracy, ny_profile, vector_sets
from tanspace.synth.ecp5 import FACES, fits_block_ram

FORMS = ("quick", "default", "long")
#: the |Ny| limits of the conclusions' "share of the sphere" figures
SHARE_THRESHOLDS = (0.9, 0.99)


def profiles() -> tuple[tuple[str, str, Spec], ...]:
    """The curves of the error-against-|Ny| plot: (label, accuracy family, spec): formula
    (9)'s ROM at each sample point, its float limit, the robust cores and the baseline."""
    f9 = role("formula9").family
    return (
        (f"{f9}, 1024 left (the paper)", f9, Spec(rom_sample="left")),
        (f"{f9}, 1024 mid", f9, Spec()),
        (f"{f9}, 1024 minimax", f9, Spec(rom_sample="minimax")),
        (f"{f9}, exact A_R(Ny) in float", NY_LIMIT, Spec()),
        *((d.family, d.family, Spec()) for d in (role("pole_safe_unit"), role("pole_safe"), role("baseline"))),
    )


def report_render_cores() -> tuple[str, str]:
    """The cores the report renders the map scenes through: Fig. 2 as drawn, and robust."""
    return role("as_drawn").name, role("pole_safe").name


def mesh_render_cores() -> tuple[str, str]:
    """The cores the report renders the showcase mesh through: formula (9), and robust."""
    return role("formula9").name, role("pole_safe").name


def plan(form: str) -> Plan:
    if form == "quick":
        # unique-UV atlases of 512 texels a side, not the meshes' own density (3,000-4,000 a side:
        # half the quick form's time); tests/test_unique.py holds the atlases at their density
        return Plan((12, 16), (10,), ("left", "mid"), (11,), (), False, 2000, (96, 96), (64, 64), atlas_size=512)
    long = form == "long"
    return Plan(
        (10, 12, 14, 16, 18),
        (8, 9, 10, 11, 12) if not long else (8, 9, 10, 11, 12, 13),
        ("left", "mid", "minimax"),
        (10, 11, 12),
        (10, 12, 14, 16, 18) if long else (12, 16, 18),
        True,
        100_000,
        (256, 256),
        (256, 256),
    )


def sweep_values(p: Plan) -> dict[str, tuple]:
    """The values the plan sweeps each swept Spec field over."""
    # the rsqrt tables' sizes share one range of the plan (robust_bits)
    return {
        "rom_addr_bits": p.rom_bits,
        "rom_sample": p.samples,
        "robust_rsqrt_addr_bits": p.robust_bits,
        "rsqrt_addr_bits": p.robust_bits,
    }


def table_size_specs(p: Plan, names: list[str]) -> dict[Spec, list[str]]:
    """The default width at every table size each core's family sweeps that the ECP5
    mapping holds (the default tables left out), with the cores synthesised at each."""
    values = sweep_values(p)
    out: dict[Spec, list[str]] = {}
    for name in names:
        design = get_design(name)
        for axis in design.sweep:
            if axis.endswith("_addr_bits"):
                for v in values[axis]:
                    spec = replace(DEFAULT, **{axis: v})
                    if v != getattr(DEFAULT, axis) and fits_block_ram(design, spec):
                        out.setdefault(spec, []).append(name)
    return out


def sweep_specs(p: Plan) -> dict[str, list[Spec]]:
    """The formats each accuracy family is measured at (the widths, times the values
    of the Spec fields its registry entry sweeps), and the float ``ny_limit`` at each width."""
    values = sweep_values(p)
    out: dict[str, list[Spec]] = {}
    for family in families():
        axes = family_design(family).sweep
        out[family] = [
            Spec(width=w, **dict(zip(axes, combo, strict=True)))
            for w in p.widths
            for combo in itertools.product(*(values[a] for a in axes))
        ]
    out[NY_LIMIT] = [Spec(width=w) for w in p.widths]
    return out


def quantisation_only(vs: VectorSet) -> float:
    """Max angle between the exact transform of the W=16 inputs and that of the float ones."""
    _, _, ref_q = vs.quantised(DEFAULT)
    ok = np.isfinite(ref_q).all(1)
    return float(np.nanmax(angle_deg(ref_q[ok], vs.ref[ok])))


def measure_mesh_part(img_dir: Path, p: Plan, log: Callable[[str], None] = print) -> tuple[list[dict], dict]:
    """The report's mesh part: the generated test meshes through every core's model, and
    the showcase mesh through the RTL of the mesh render cores: (meshes, renders)."""
    meshes = measure_meshes(img_dir / "meshes", p.render_size, log=log, atlas_size=p.atlas_size)
    mirrored, _ = mesh_scene(SHOWCASE, img_dir / "meshes", p.render_size)
    renders = {}
    for variant in mesh_render_cores():
        d = img_dir / "renders" / f"{variant}_{MESH_SCENE}"
        renders[(variant, MESH_SCENE)] = render_scene(
            mirrored, get_design(variant), p.sim, DEFAULT, d, log=lambda *_: None
        )
    return meshes, renders


#: the report's LocalCluster: a worker process per core (2 on the machines here)
WORKERS = os.cpu_count() or 2


@functools.lru_cache(maxsize=1)
def sweep_inputs(form: str) -> tuple[dict[str, VectorSet], sc.Prepared]:
    """The sweep's seeded vector sets and the sphere its model renders draw, for ``form``:
    made once per process (the report's and each worker's; the same seeds give the same
    vectors everywhere)."""
    p = plan(form)
    sets = vector_sets(form == "quick")
    sphere = SCENES[scene_for("exact")].ready(Request(nmap=default_map(*p.map_size), size=p.render_size))
    return sets, sphere


def sweep_job(form: str, design: str, spec: Spec) -> Accuracy:
    """One row of the accuracy sweep: ``design`` (an accuracy family, or NY_LIMIT) at
    ``spec`` on ``form``'s vector sets, with its model render of the sphere; as the report
    or a cluster's worker runs it."""
    sets, sphere = sweep_inputs(form)
    acc = accuracy(design, spec, sets)
    if design != NY_LIMIT:
        acc.render = model_render(sphere, family_design(design), spec)
    return acc


def sweep_rows(form: str, client: Any = None) -> dict[str, list[Accuracy]]:
    """Every row of the accuracy sweep, by design in the plan's order: a job each on
    ``client`` (a dask Client) if given, else one after another here."""
    if client is None:
        return _by_design([sweep_job(*job) for job in sweep_jobs(form)], form)
    return start_sweep(form, client).results()


def sweep_jobs(form: str) -> list[tuple[str, str, Spec]]:
    """The sweep's jobs, (form, design, spec), in the plan's order."""
    return [(form, design, spec) for design, specs in sweep_specs(plan(form)).items() for spec in specs]


def start_sweep(form: str, client: Any) -> cluster.Pending:
    """The sweep's jobs submitted to ``client`` without waiting; ``results()`` gives its rows."""
    jobs = sweep_jobs(form)
    tag = uuid.uuid4().hex[:8]
    names = [f"sweep {design} {spec.tag}" for _, design, spec in jobs]
    futures = [
        client.submit(sweep_job, *job, key=cluster.job_key("sweep", tag, i), pure=False) for i, job in enumerate(jobs)
    ]
    return cluster.Pending(client, futures, names, finish=lambda got: _by_design(got, form))


def _by_design(results: list[Accuracy], form: str) -> dict[str, list[Accuracy]]:
    rows: dict[str, list[Accuracy]] = {}
    for (_, design, _), acc in zip(sweep_jobs(form), results, strict=True):
        rows.setdefault(design, []).append(acc)
    return rows


def synthesis_items(p: Plan) -> tuple[list[tuple[str, Spec]], list[tuple[str, Spec, str]]]:
    """The report's synthesis runs: the (design, format) pairs of its core figures, in the
    order its tables list them (every design at the default formats, every pipelined core
    at every width and at every table size its family sweeps), and every (design, format,
    face) to make, the AXI faces of the cores at the default formats included."""
    # every pipelined core (Fig. 2 as drawn is kept unregistered on purpose) at every width
    at_widths = [n for n in CORES if n != role("as_drawn").name]
    pairs = [(n, DEFAULT) for n in DESIGNS]
    pairs += [(n, Spec(width=w)) for w in p.synth_widths if w != DEFAULT.width for n in at_widths]
    pairs += [(n, spec) for spec, names in table_size_specs(p, at_widths).items() for n in names]
    pairs = list(dict.fromkeys(pairs))
    items = [(n, spec, "core") for n, spec in pairs]
    items += [(n, DEFAULT, face) for face in FACES for n in CORES if (n, DEFAULT, face) not in items]
    return pairs, items


def gate_counts() -> dict[str, Any]:
    """Every core's CMOS gate count at the default formats (tanspace.synth.cmos), here."""
    from tanspace.synth.cmos import gate_count

    return {n: gate_count(get_design(n), DEFAULT) for n in CORES}


def start_gate_counts(client: Any) -> cluster.Pending:
    """:func:`gate_counts` as jobs on ``client``, not waited for."""
    from tanspace.synth.cmos import gate_job

    names = [f"CMOS gates of {n}" for n in CORES]
    finish = lambda counts: dict(zip(CORES, counts, strict=True))  # noqa: E731
    return cluster.start_jobs(client, gate_job, [(n, DEFAULT) for n in CORES], names, finish=finish)


def measure(
    out_dir: Path, form: str = "default", log: Callable[[str], None] = print, scheduler: str | None = None
) -> ReportData:
    """Run every measurement of ``form``; the RTL renders' images go under
    ``out_dir/report/renders``. The independent jobs (the sweep's model runs, every
    synthesis and nextpnr run, the CMOS gate counts, the fits' synthesis) go to one dask cluster
    (tanspace.cluster: a LocalCluster of WORKERS processes by default, or ``scheduler``);
    ``scheduler="threads"``: the sweep here, the synthesis on threads. The quick form,
    without synthesis, runs its sweep here unless given a scheduler."""
    if form not in FORMS:
        raise ValueError(f"report form {form!r}: expected one of {FORMS}")
    where = cluster.choose(scheduler)
    local_only = where == cluster.THREADS or (form == "quick" and scheduler is None and where == cluster.LOCAL)
    with nullcontext(None) if local_only else cluster.connect(where, WORKERS) as client:
        return _measure(out_dir, form, log, client)


def _measure(out_dir: Path, form: str, log: Callable[[str], None], client: Any) -> ReportData:
    t_start = time.perf_counter()
    p = plan(form)
    img_dir = out_dir / "report"
    img_dir.mkdir(parents=True, exist_ok=True)
    sets, _ = sweep_inputs(form)
    nmap = default_map(*p.map_size)
    # on a cluster, the sweep's model runs and then every synthesis job are handed to the
    # workers first, to run while this process simulates and renders; waited for below
    pending: list[cluster.Pending] = []
    if client is not None:
        pending.append(start_sweep(form, client))
        if p.synth:
            from tanspace.synth.ecp5 import start_synthesis

            pending.append(start_synthesis(client, synthesis_items(p)[1], log=log))
            pending.append(start_gate_counts(client))
    try:
        return _measure_here(p, form, img_dir, sets, nmap, log, client, pending, t_start)
    except BaseException:
        for jobs in pending:
            jobs.cancel()
        raise


def _measure_here(p, form, img_dir, sets, nmap, log, client, pending, t_start) -> ReportData:
    """measure's work in this process, and the wait for the cluster's ``pending`` jobs."""
    # ---- cost at the default formats: simulation -------------------------------------------------
    measured = {n: measure_core(get_design(n), DEFAULT, sets[UNIFORM], sim=p.sim) for n in CORES}
    log(f"RTL: {', '.join(f'{n} {m.cycles_per_vector:.2f} cycles/vector' for n, m in measured.items())}")
    swap_cells: dict[str, int] = {}
    if p.synth:
        from tanspace.synth.ecp5 import synthesize_module

        swap_cells = synthesize_module("f9_axis_swap", ["f9_axis_swap.v"], {"W": DEFAULT.width})

    # ---- renders through the RTL: Fig. 2 as drawn beside robust ------------------------------------
    renders = {}
    for variant in report_render_cores():
        for scene in REPORT_SCENES:
            d = img_dir / "renders" / f"{variant}_{scene}"
            prepared = SCENES[scene].ready(Request(nmap=nmap, size=p.render_size))
            renders[(variant, scene)] = render_scene(
                prepared, get_design(variant), p.sim, DEFAULT, d, log=lambda *_: None
            )
    # ---- meshes: the generated test meshes through every core's model, and one through the RTL ------
    meshes, mesh_renders = measure_mesh_part(img_dir, p, log)
    renders.update(mesh_renders)
    log(f"renders: {len(renders)} through the RTL ({time.perf_counter() - t_start:.0f} s)")

    # ---- the cheapest core per scene (tanspace fit): searched here while the cluster
    # synthesises, its winners' synthesis queued behind; with synthesis only ----
    searched, fit_figures = [], None
    if p.synth:
        from tanspace.report.fits import search_fits, start_fits

        searched = search_fits(img_dir, log)
        log(f"fits: {len(searched)} (scene, budget) pairs searched ({time.perf_counter() - t_start:.0f} s)")
        if client is not None:
            fit_figures = start_fits(client, searched, log)
            pending.append(fit_figures)

    # ---- accuracy sweep -------------------------------------------------------------------
    rows = pending[0].results() if pending else sweep_rows(form)
    log(f"sweep: {sum(len(v) for v in rows.values())} designs measured ({time.perf_counter() - t_start:.0f} s)")

    # ---- synthesis ------------------------------------------------------------------------------------
    synth = {}
    axis_synth = {}
    gates = {}
    fits = []
    if p.synth:
        from tanspace.synth.ecp5 import synthesize_many

        pairs, items = synthesis_items(p)
        made = pending[1].results() if pending else synthesize_many(items, log=log, scheduler=cluster.THREADS)
        got = dict(zip(items, made, strict=True))
        synth = {(n, spec): got[(n, spec, "core")] for n, spec in pairs}
        log(f"synthesis: {len(synth)} results ({time.perf_counter() - t_start:.0f} s)")
        axis_synth = {n: {face: got[(n, DEFAULT, face)] for face in FACES} for n in CORES}
        gates = pending[2].results() if pending else gate_counts()
        log(f"gate counts: {len(gates)} cores ({time.perf_counter() - t_start:.0f} s)")
        from tanspace.report.fits import check_fits, figures_here

        figures = fit_figures.results() if fit_figures is not None else figures_here(searched, log=log)
        fits = check_fits(searched, figures, img_dir, p.sim, log)
        log(f"fits: {len(fits)} (scene, budget) pairs ({time.perf_counter() - t_start:.0f} s)")

    # ---- simulation speed ---------------------------------------------------------------------
    from tanspace.sim.speed import all_rates

    k = p.sim_speed_vectors
    a_q, n_q = quantize(sets[UNIFORM].a[:k], DEFAULT), quantize(sets[UNIFORM].n[:k], DEFAULT)
    speeds = all_rates(role("formula9"), DEFAULT, np.concatenate([a_q, n_q], axis=1))

    # ---- |Ny| profile (against the quantised inputs' exact transform) -----------------------------
    edges = np.logspace(-6, 0, 25)
    curves = {label: ny_profile(design, spec, sets, edges).tolist() for label, design, spec in profiles()}

    return ReportData(
        form=form,
        written=_dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        seconds=time.perf_counter() - t_start,
        cpus=os.cpu_count() or 1,
        plan=p,
        sets={name: len(vs.a) for name, vs in sets.items()},
        sphere_share_below={t: float(np.mean(np.abs(sets[UNIFORM].ny) < t)) for t in SHARE_THRESHOLDS},
        quantisation_only_deg=quantisation_only(sets[POLE]),
        accuracy=rows,
        measured=measured,
        synth=synth,
        swap_cells=swap_cells,
        renders=renders,
        speeds=[(name, float(rate)) for name, rate in speeds],
        ny_edges=edges.tolist(),
        ny_profiles=curves,
        meshes=meshes,
        gates=gates,
        axis_synth=axis_synth,
        fits=fits,
    )
