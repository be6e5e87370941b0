"""Blender as an outside oracle for the mesh frames and the decode: scripts/blender_oracle.py
run by the Python of ``.venv-blender`` (the ``bpy`` wheel, Blender 5.0 as a Python
module; it pins numpy < 2, so it lives beside the project's venv, installed by
scripts/bootstrap.sh from scripts/blender-requirements.txt). ``TS_BLENDER_PYTHON``
names another interpreter that has ``bpy``."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from tanspace import procs

ROOT = Path(__file__).resolve().parents[2]
ORACLE = ROOT / "scripts" / "blender_oracle.py"
REQUIREMENTS = ROOT / "scripts" / "blender-requirements.txt"


class BlenderMissing(RuntimeError):
    """No Python with ``bpy`` here; the message says how to get one."""


class BlenderFailed(RuntimeError):
    """The oracle ran and failed; the message is its one line."""


def blender_python() -> Path:
    """The interpreter that has ``bpy`` (BlenderMissing if there is none)."""
    given = os.environ.get("TS_BLENDER_PYTHON")
    path = Path(given) if given else ROOT / ".venv-blender" / "bin" / "python"
    if not path.is_file():
        raise BlenderMissing(
            f"no Blender Python at {path}: `make bootstrap` installs bpy ({REQUIREMENTS.name}) into .venv-blender "
            "(Python 3.11 needed), or set TS_BLENDER_PYTHON"
        )
    return path


def run_oracle(jobs: list[dict], log=lambda _line: None) -> list[str]:
    """Run scripts/blender_oracle.py on ``jobs`` (its docstring lists them); its lines."""
    python = blender_python()
    with tempfile.TemporaryDirectory(prefix="tanspace-blender-") as tmp:
        job_file = Path(tmp) / "jobs.json"
        job_file.write_text(json.dumps(jobs))
        env = dict(os.environ, PYTHONNOUSERSITE="1")
        env.pop("PYTHONPATH", None)  # the project's venv must not leak into Blender's
        try:
            res = procs.run([str(python), str(ORACLE), str(job_file)], cwd=Path(tmp), env=env, text=True)
        except OSError as exc:
            raise BlenderFailed(f"{python}: {exc}") from None
    said = [line for line in res.stdout.splitlines() if line.startswith("blender_oracle:")]
    for line in said:
        log(line)
    if res.returncode != 0:
        tail = (res.stderr or res.stdout or "").strip().splitlines()
        last = said[-1] if said else (tail[-1] if tail else "no output")
        raise BlenderFailed(f"Blender's oracle exited with {res.returncode}: {last}")
    return said


def available() -> bool:
    try:
        blender_python()
    except BlenderMissing:
        return False
    return True
