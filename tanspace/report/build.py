"""``tanspace sweep`` (``make report``): measure, write the data, then the report.

Three steps, each reading only what the one before wrote: tanspace.report.measure
runs every measurement and returns a ReportData; it is saved as
``<out>/report/data.json``; tanspace.report.plots and tanspace.report.tables write
the PNGs and ``<out>/report.md`` from that data alone (``tanspace sweep --from-data``
redoes the last step on a saved file). Nothing in the report is typed by hand.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from tanspace.report.data import ReportData
from tanspace.report.measure import measure
from tanspace.report.plots import write_plots
from tanspace.report.tables import report_text

DATA = Path("report") / "data.json"  # under the output folder


def write(data: ReportData, out_dir: Path) -> Path:
    """The plots and report.md from ``data``; returns the report's path. (The RTL
    renders' images the report shows are measured artefacts: they stay where
    measuring wrote them, under the original folder's report/renders.)"""
    (out_dir / "report").mkdir(parents=True, exist_ok=True)
    plots = write_plots(data, out_dir / "report")
    path = out_dir / "report.md"
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(report_text(data, plots))
    tmp.replace(path)
    return path


def run(out_dir: Path, form: str = "default", log: Callable[[str], None] = print, scheduler: str | None = None) -> Path:
    data = measure(out_dir, form, log=log, scheduler=scheduler)
    data.save(out_dir / DATA)
    path = write(data, out_dir)
    log(f"report: {path} ({data.seconds:.0f} s)")
    return path


def update_meshes(out_dir: Path, data_file: Path, log: Callable[[str], None] = print) -> Path:
    """The mesh part measured again (the test meshes through every core's model, the
    showcase mesh through the RTL) into the data of ``data_file``, the rest kept as it
    was measured; its data saved under ``out_dir`` and report.md written from it."""
    import datetime as _dt

    from tanspace.report.measure import measure_mesh_part

    data = ReportData.load(data_file)
    t0 = time.perf_counter()
    data.meshes, renders = measure_mesh_part(out_dir / "report", data.plan, log)
    data.renders.update(renders)
    data.meshes_written = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    data.save(out_dir / DATA)
    path = write(data, out_dir)
    log(f"report: {path}, its mesh part measured again ({time.perf_counter() - t0:.0f} s)")
    return path


def update_axis(
    out_dir: Path, data_file: Path, log: Callable[[str], None] = print, scheduler: str | None = None
) -> Path:
    """The AXI face's synthesis (every core behind hdl/ts_axis.v at the default formats)
    measured again into the data of ``data_file``, the rest kept as it was measured; its
    data saved under ``out_dir`` and report.md written from it."""
    from tanspace.registry import CORES
    from tanspace.report.cost import axis_synthesis

    data = ReportData.load(data_file)
    if not data.synth:
        raise ValueError(f"{data_file}: a report without synthesis (the quick form): nothing to set the face beside")
    t0 = time.perf_counter()
    data.axis_synth = axis_synthesis(CORES, log=log, scheduler=scheduler)
    data.save(out_dir / DATA)
    path = write(data, out_dir)
    log(f"report: {path}, the AXI face synthesised again ({time.perf_counter() - t0:.0f} s)")
    return path


def update_fits(
    out_dir: Path, data_file: Path, log: Callable[[str], None] = print, scheduler: str | None = None
) -> Path:
    """The cheapest core per scene (tanspace.report.fits) measured again into the data of
    ``data_file``, the rest kept as it was measured; its data saved under ``out_dir`` and
    report.md written from it."""
    import datetime as _dt

    from tanspace.report.fits import measure_fits

    data = ReportData.load(data_file)
    if not data.synth:
        raise ValueError(f"{data_file}: a report without synthesis (the quick form): nothing to set the fits beside")
    t0 = time.perf_counter()
    data.fits = measure_fits(out_dir / "report", data.plan.sim, log=log, scheduler=scheduler)
    data.fits_written = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    data.save(out_dir / DATA)
    path = write(data, out_dir)
    log(f"report: {path}, the cheapest core per scene measured again ({time.perf_counter() - t0:.0f} s)")
    return path


def rewrite(out_dir: Path, data_file: Path) -> Path:
    """report.md and its plots again from a saved data file (no measuring)."""
    return write(ReportData.load(data_file), out_dir)
