"""Regression-wide hooks: after a session that ran testbenches, merge their
functional coverage across every build and simulator and fail on a bin none hit.

The merged summary is printed last, after pytest's own short summary, so a failing
test's message comes first; with tests already failed the empty bins are reported
as what follows from them, not as one more failure. A shard of a split regression
(``make test SPLITS=n GROUP=i``, TS_SHARD set) reports its builds' coverage and
leaves the gate to the merge of every shard's (``tanspace coverage-merge``)."""

from __future__ import annotations

import os
import time

import pytest

_START = time.time()
_SUMMARY = pytest.StashKey[tuple[str, list[str]]]()
_SHARD = pytest.StashKey[str]()
_IN_TESTS = [0.0]  # seconds every process of the session spent in tests (their set-up and teardown too)


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """Each phase of each test, as the controller sees it (an xdist worker's reports
    included): the time table tells time in tests from time between them."""
    _IN_TESTS[0] += report.duration


def pytest_configure(config: pytest.Config) -> None:
    """A checkout Verilator cannot build under (a path with a space) stops here, in
    tanspace.sim.toolchain's one line: the regression builds every core on Verilator."""
    from tanspace.sim.toolchain import SpacedPathError, ToolchainError, use_verilator

    if hasattr(config, "workerinput"):
        return
    try:
        use_verilator()
    except SpacedPathError as exc:
        pytest.exit(f"tanspace: {exc}", returncode=pytest.ExitCode.USAGE_ERROR)
    except ToolchainError:
        pass  # a missing or old Verilator: its tests say so, each in its own line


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
    shard = os.environ.get("TS_SHARD")
    session.config.stash[_SUMMARY] = (f"{text}\n-> {out}", [] if shard else empty)
    if shard:
        session.config.stash[_SHARD] = shard
    elif empty and exitstatus == pytest.ExitCode.OK:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


@pytest.hookimpl(trylast=True)
def _time_table(terminalreporter, config: pytest.Config) -> None:
    """Where the session's time went (tanspace/timing.py): builds, simulations, synthesis
    and proofs summed per kind and tool, then the rest of the workers' time: in tests
    (outside any record) and between them."""
    from tanspace.timing import records, table

    recs = records(_START)
    if not recs:
        return
    n = getattr(config.option, "numprocesses", None)
    workers = n if isinstance(n, int) and n > 0 else (os.cpu_count() or 1) if n else 1
    terminalreporter.write_line("")
    terminalreporter.write_line("where the time went (wall seconds summed over the session's processes):")
    for line in table(recs, wall=time.time() - _START, workers=workers, in_tests=_IN_TESTS[0]).splitlines():
        terminalreporter.write_line(line)


def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    if hasattr(config, "workerinput"):
        return
    _time_table(terminalreporter, config)
    if _SUMMARY not in config.stash:
        return
    text, empty = config.stash[_SUMMARY]
    terminalreporter.write_line("")
    for line in text.splitlines():
        terminalreporter.write_line(line)
    if _SHARD in config.stash:
        terminalreporter.write_line(
            f"coverage: shard {config.stash[_SHARD]}: not gated here; merge every shard's build/sim with "
            ".venv/bin/tanspace coverage-merge DIR ..."
        )
        return
    if not empty:
        return
    bins = ", ".join(empty[:8])
    if exitstatus == pytest.ExitCode.OK:
        terminalreporter.write_line(f"FAILED: {len(empty)} functional coverage bins no build hit: {bins}", red=True)
    else:
        terminalreporter.write_line(
            f"coverage: {len(empty)} bins no build hit ({bins}), after the failures above: see their messages first",
            yellow=True,
        )
