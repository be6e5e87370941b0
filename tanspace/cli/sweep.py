"""``tanspace sweep`` (``make report``): the speed-against-error report, or a part of it measured again."""

from __future__ import annotations

import argparse
from pathlib import Path

from tanspace.cli.common import CheckFailed, log
from tanspace.cluster import SCHEDULER_HELP, ClusterError, SchedulerUnreachable
from tanspace.inputs import InputError, writable_target


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, default=Path("renders"), help="folder (default renders)")
    p.add_argument("--scheduler", help="the synthesis jobs: " + SCHEDULER_HELP)
    form = p.add_mutually_exclusive_group()
    form.add_argument("--quick", action="store_true", help="small sets, two widths, no synthesis (the regression's)")
    form.add_argument("--long", action="store_true", help="every width in synthesis, ROMs up to 8192 (LONG=1)")
    form.add_argument(
        "--from-data", type=Path, metavar="DATA.json", help="rewrite report.md and its plots from a saved data file"
    )
    form.add_argument(
        "--update-meshes",
        type=Path,
        metavar="DATA.json",
        help="measure the mesh part again into a saved data file (the rest as it was), then rewrite the report",
    )
    form.add_argument(
        "--update-axis",
        type=Path,
        metavar="DATA.json",
        help="synthesise every core behind its AXI face again into a saved data file, then rewrite the report",
    )
    form.add_argument(
        "--update-fit",
        type=Path,
        metavar="DATA.json",
        help="fit every core to each report scene again (tanspace fit) into a saved data file, then rewrite the report",
    )


def run(args: argparse.Namespace) -> int:
    from tanspace.report.build import rewrite, run

    writable_target(args.out, "--out", folder=True)  # before a sweep of an hour
    for option, update in (
        ("update_meshes", "update_meshes"),
        ("update_axis", "update_axis"),
        ("update_fit", "update_fits"),
    ):
        data_file = getattr(args, option)
        if data_file is None:
            continue
        from tanspace.report import build

        if not data_file.is_file():
            raise InputError(f"--{option.replace('_', '-')} {data_file}: no such file (a report's data.json)")
        try:
            extra = {"scheduler": args.scheduler} if update in ("update_axis", "update_fits") else {}
            getattr(build, update)(args.out, data_file, log=log, **extra)
        except (ValueError, SchedulerUnreachable) as exc:
            raise InputError(str(exc)) from None
        except ClusterError as exc:
            raise CheckFailed(str(exc)) from None
        return 0
    if args.from_data is not None:
        if not args.from_data.is_file():
            raise InputError(f"--from-data {args.from_data}: no such file (run `make report` first)")
        try:
            path = rewrite(args.out, args.from_data)
        except ValueError as exc:
            raise InputError(str(exc)) from None
        log(f"report: {path} (from {args.from_data})")
        return 0
    form = "quick" if args.quick else ("long" if args.long else "default")
    try:
        run(args.out, form=form, log=log, scheduler=args.scheduler)
    except SchedulerUnreachable as exc:
        raise InputError(str(exc)) from None
    except ClusterError as exc:
        raise CheckFailed(str(exc)) from None
    return 0
