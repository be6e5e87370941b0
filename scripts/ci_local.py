#!/usr/bin/env python3
"""Run .github/workflows/ci.yml's jobs on this machine, as the workflow defines them: each
job (each matrix entry) in a fresh clone of this checkout's HEAD, its `run:` steps in bash
with the workflow's, the job's and the matrix's variables, in the order its `needs:` give;
actions/checkout is the clone, actions/upload-artifact and download-artifact copy files
through a local artifacts folder (stored relative to the matched files' common folder, as
the action stores them). A failed step fails its job and skips the rest of it but for its
`if: always()` steps; a job whose needs failed is skipped. Prints a line per step and a
table of the jobs; exits 1 when a job failed.

    python3 scripts/ci_local.py [--work DIR] [--job NAME ...] [--dry-run]

Ctrl-C or SIGTERM stops the running step and every process below it (make, pytest's
workers, the simulators, synthesis and dask processes they started), then exits 130.
Uncommitted changes are not in the clones: commit first. The machine's own caches (pip's,
YoWASP's, ccache's) are shared by the jobs, as a CI cache would be; the apt steps run as
written (as root, on Debian, they find the packages there).
"""

from __future__ import annotations

import argparse
import fnmatch
import glob
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from tanspace import procs  # noqa: E402  (the standard library only: no venv needed to stop a step)

WORKFLOW = ROOT / ".github" / "workflows" / "ci.yml"
_EXPR = re.compile(r"\$\{\{\s*([\w.-]+)\s*\}\}")


class WorkflowError(ValueError):
    """Something in the workflow this runner does not do (named, with its job)."""


@dataclass
class Run:
    """One job of the plan: a job and one entry of its matrix."""

    job: str
    matrix: dict[str, object]
    steps: list[dict]
    env: dict[str, str]
    needs: list[str]
    status: str = "pending"
    seconds: float = 0.0
    log: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.job + "".join(f"-{v}" for v in self.matrix.values())


def load(path: Path = WORKFLOW) -> dict:
    """The workflow as a dict (YAML 1.1 reads the `on:` key as True: put back as "on")."""
    data = yaml.safe_load(path.read_text())
    if True in data:
        data["on"] = data.pop(True)
    return data


def order(jobs: dict[str, dict]) -> list[str]:
    """The jobs in an order their `needs:` allow; WorkflowError on an unknown need or a cycle."""
    done: list[str] = []
    pending = dict(jobs)
    while pending:
        ready = [j for j, spec in pending.items() if all(n in done for n in _needs(spec))]
        for j, spec in pending.items():
            for n in _needs(spec):
                if n not in jobs:
                    raise WorkflowError(f"job {j}: needs {n!r}, which is not a job")
        if not ready:
            raise WorkflowError(f"jobs {', '.join(pending)}: their needs form a cycle")
        for j in ready:
            done.append(j)
            del pending[j]
    return done


def _needs(spec: dict) -> list[str]:
    needs = spec.get("needs", [])
    return [needs] if isinstance(needs, str) else list(needs)


def expand(text: str, matrix: dict[str, object], job: str) -> str:
    """``${{ matrix.X }}`` replaced by its value; any other expression is refused."""

    def one(m: re.Match) -> str:
        key = m.group(1)
        if key.startswith("matrix.") and key[7:] in matrix:
            return str(matrix[key[7:]])
        raise WorkflowError(f"job {job}: ${{{{ {key} }}}}: only matrix values are expanded here")

    return _EXPR.sub(one, text)


def plan(data: dict) -> list[Run]:
    """Every job of the workflow, one Run per matrix entry, in an order its needs allow."""
    base_env = {k: str(v) for k, v in (data.get("env") or {}).items()}
    runs = []
    for job in order(data["jobs"]):
        spec = data["jobs"][job]
        matrix = (spec.get("strategy") or {}).get("matrix") or {}
        if any(not isinstance(v, list) for v in matrix.values()) or len(matrix) > 1:
            raise WorkflowError(f"job {job}: only a matrix of one list is run here")
        entries = [{k: v} for k, vals in matrix.items() for v in vals] or [{}]
        env = {**base_env, **{k: str(v) for k, v in (spec.get("env") or {}).items()}}
        for entry in entries:
            runs.append(Run(job, entry, spec["steps"], env, _needs(spec)))
    return runs


def _stored(files: list[Path]) -> Path:
    """The folder the upload action stores ``files`` relative to: their common ancestor."""
    return Path(os.path.commonpath([str(f.parent) for f in files])) if files else Path(".")


def upload(step: dict, clone: Path, artifacts: Path, run: Run) -> str:
    name = expand(step["with"]["name"], run.matrix, run.job)
    patterns = [p.strip() for p in expand(step["with"]["path"], run.matrix, run.job).splitlines() if p.strip()]
    files = sorted({Path(f) for p in patterns for f in glob.glob(str(clone / p)) if Path(f).is_file()})
    if not files:
        # the action's if-no-files-found: warn (its default), error or ignore
        found = step["with"].get("if-no-files-found", "warn")
        message = f"upload {name}: no file matches {', '.join(patterns)}"
        if found == "error":
            raise WorkflowError(message)
        return f"{message}: nothing uploaded" + (" (warning)" if found == "warn" else "")
    base = _stored(files)
    for f in files:
        dst = artifacts / name / f.relative_to(base)
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(f, dst)
    return f"uploaded {len(files)} files as {name}"


def download(step: dict, clone: Path, artifacts: Path, run: Run) -> str:
    pattern = expand(step["with"].get("pattern", step["with"].get("name", "*")), run.matrix, run.job)
    dest = clone / expand(step["with"].get("path", "."), run.matrix, run.job)
    stored = artifacts.glob("*") if artifacts.exists() else []
    names = sorted(p.name for p in stored if fnmatch.fnmatch(p.name, pattern))
    if not names:
        raise WorkflowError(f"download {pattern}: no artifact of that name was uploaded")
    for name in names:
        shutil.copytree(artifacts / name, dest / name, dirs_exist_ok=True)
    return f"downloaded {', '.join(names)} into {dest.relative_to(clone)}"


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread as Ctrl-C is, so the running step is stopped."""


def _terminated(signum: int, frame: object) -> None:
    raise Terminated


def run_step(cmd: str, clone: Path, env: dict[str, str]) -> int:
    """``bash -e -c cmd`` in the clone, its exit code; an interrupt (Ctrl-C, SIGTERM)
    stops it and every process below it before it goes on up (SIGTERM, then SIGKILL
    after procs.STOP_WAIT_S)."""
    proc = subprocess.Popen(["bash", "-e", "-c", cmd], cwd=clone, env=env)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        procs.stop_tree(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=procs.STOP_WAIT_S)
        except subprocess.TimeoutExpired:
            procs.stop_tree(proc.pid, signal.SIGKILL)
            proc.wait()
        raise


def run_job(run: Run, work: Path, dry: bool) -> None:
    clone, artifacts = work / run.name, work / "artifacts"
    env = {**os.environ, **run.env, "CI": "true"}
    failed = False
    t0 = time.monotonic()
    for step in run.steps:
        always = str(step.get("if", "")).strip() in ("always()", "${{ always() }}")
        if failed and not always:
            continue
        uses, what = step.get("uses", ""), step.get("name") or step.get("uses") or step.get("run", "")[:40]
        try:
            if dry:
                line = uses or expand(step["run"], run.matrix, run.job)
                print(f"{run.name}: would run: {line}", flush=True)
                continue
            if uses.startswith("actions/checkout@"):
                if clone.exists():
                    shutil.rmtree(clone)
                subprocess.run(["git", "clone", "--quiet", "--no-hardlinks", str(ROOT), str(clone)], check=True)
                head = subprocess.check_output(["git", "-C", str(clone), "rev-parse", "--short", "HEAD"], text=True)
                said = f"cloned {head.strip()}"
            elif uses.startswith("actions/upload-artifact@"):
                said = upload(step, clone, artifacts, run)
            elif uses.startswith("actions/download-artifact@"):
                said = download(step, clone, artifacts, run)
            elif uses:
                raise WorkflowError(f"job {run.job}: {uses}: not an action this runner knows")
            else:
                cmd = expand(step["run"], run.matrix, run.job)
                code = run_step(cmd, clone, env)
                if code:
                    raise subprocess.CalledProcessError(code, cmd)
                said = "ok"
        except (subprocess.CalledProcessError, WorkflowError, OSError) as exc:
            failed = True
            said = f"FAILED: {exc}"
        print(f"{run.name}: {what}: {said} [{time.monotonic() - t0:.0f} s]", flush=True)
    run.seconds = time.monotonic() - t0
    run.status = "failed" if failed else ("planned" if dry else "passed")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workflow", type=Path, default=WORKFLOW, help="the workflow file (default the project's)")
    ap.add_argument("--work", type=Path, default=Path("/tmp/tanspace-ci-local"), help="folder for the clones")
    ap.add_argument("--job", action="append", help="run only this job (repeatable; its needs are not run)")
    ap.add_argument("--dry-run", action="store_true", help="print each job's steps, run nothing")
    args = ap.parse_args(argv)
    try:
        runs = plan(load(args.workflow))
    except (WorkflowError, OSError, yaml.YAMLError, KeyError) as exc:
        print(f"ci_local: error: {args.workflow}: {exc}", file=sys.stderr)
        return 2
    if args.job:
        unknown = set(args.job) - {r.job for r in runs}
        if unknown:
            print(f"ci_local: error: --job {', '.join(sorted(unknown))}: not a job of {args.workflow}", file=sys.stderr)
            return 2
        runs = [r for r in runs if r.job in args.job]
    args.work.mkdir(parents=True, exist_ok=True)
    if not args.dry_run and not args.job:
        shutil.rmtree(args.work / "artifacts", ignore_errors=True)  # a whole run starts with none
    signal.signal(signal.SIGTERM, _terminated)
    try:
        for r in runs:
            if any(o.status == "failed" for o in runs if o.job in r.needs):
                r.status = "skipped (a job it needs failed)"
                continue
            run_job(r, args.work, args.dry_run)
    except KeyboardInterrupt as exc:
        print(f"ci_local: {'terminated' if isinstance(exc, Terminated) else 'interrupted'}", file=sys.stderr)
        return 130
    print("\n| job | result | seconds |\n|---|---|---|")
    for r in runs:
        print(f"| {r.name} | {r.status} | {r.seconds:.0f} |")
    return 1 if any(r.status.startswith(("failed", "skipped")) for r in runs) else 0


if __name__ == "__main__":
    raise SystemExit(main())
