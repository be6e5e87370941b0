"""Regression-wide hooks: after a session that ran testbenches, merge their
functional coverage across every build and simulator and fail on a bin none hit."""

from __future__ import annotations

import time

import pytest

_START = time.time()


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    if hasattr(session.config, "workerinput"):
        return  # an xdist worker: the controller merges once all have finished
    from tanspace.sim.build import BUILD
    from tanspace.sim.coverage import functional_files, merge_functional

    files = functional_files(_START)
    if not files:
        return
    text, empty = merge_functional(files)
    out = BUILD / "cov" / "functional.txt"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text + "\n")
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line("")
        for line in text.splitlines():
            reporter.write_line(line)
        reporter.write_line(f"-> {out}")
    if empty:
        if reporter is not None:
            reporter.write_line(
                f"FAILED: {len(empty)} functional coverage bins no build hit: {', '.join(empty[:8])}", red=True
            )
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
