"""Child processes that an interrupt stops at once: a simulator, a synthesis or a
place-and-route run started from a pool's worker thread, and a simulator's build.

Ctrl-C or SIGTERM raises in the main thread, but the pool it unwinds through waits for
its workers, and they for their children: a batch of vectors or a seed of nextpnr held
the exit for minutes. A SIGTERM sent to tanspace alone reaches none of its children,
and a build's make and compilers ran on after the exit, into the folder the next run
builds in. :func:`started` and :func:`run` start children that :mod:`tanspace.exits`
stops, with every process below them, before the exception unwinds, and start none
while an interrupt is under way; the stop ends every other process below tanspace too."""

from __future__ import annotations

import os
import signal
import subprocess
import threading
from collections import defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from tanspace import exits

_LOCK = threading.RLock()  # re-entrant: the interrupt's stop runs in the main thread, wherever it is
_RUNNING: dict[subprocess.Popen, signal.Signals] = {}  # each child, and the signal that stops it

#: how long a child stopped by a signal it handles (make: SIGTERM) may take to clean up (seconds)
STOP_WAIT_S = 10.0


class Stopped(Exception):
    """A child not started because an interrupt is under way (the interrupt is what the
    caller sees: this one ends a worker thread)."""


def _descendants(pid: int) -> list[int]:
    """The processes below ``pid`` (Linux's /proc; elsewhere none)."""
    children: dict[int, list[int]] = defaultdict(list)
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:  # the name, in parentheses, may hold spaces: the parent's pid follows the last ")"
            parent = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue  # ended while listed
        children[parent].append(int(stat.parent.name))
    found, todo = [], [pid]
    while todo:
        below = children.get(todo.pop(), [])
        found += below
        todo += below
    return found


def _signal(pids: list[int], sig: signal.Signals) -> None:
    for pid in pids:
        try:
            os.kill(pid, sig)
        except ProcessLookupError:
            pass  # ended since it was listed


def stop_tree(pid: int, sig: signal.Signals) -> None:
    """Send ``sig`` to process ``pid`` and to every process below it (make's compilers,
    pytest's workers and their simulators too)."""
    _signal([*_descendants(pid), pid], sig)  # listed first: signalled, they are reparented


def _stop(proc: subprocess.Popen, sig: signal.Signals) -> None:
    if proc.poll() is None:
        stop_tree(proc.pid, sig)


def _stop_and_reap(proc: subprocess.Popen, sig: signal.Signals) -> None:
    """:func:`_stop`, then wait for ``proc`` (reading its pipes) up to ``STOP_WAIT_S``."""
    _stop(proc, sig)
    try:
        proc.communicate(timeout=STOP_WAIT_S)
    except subprocess.TimeoutExpired:
        pass


@contextmanager
def started(
    cmd: list[str],
    *,
    cwd: Path | None = None,
    env=None,
    text: bool = False,
    stop_with: signal.Signals = signal.SIGKILL,
) -> Iterator[subprocess.Popen]:
    """``subprocess.Popen(cmd)``, its output piped, for the block's caller to read; an
    interrupt under :func:`tanspace.exits.guarded`, or an exception that leaves the
    block while it runs, sends ``stop_with`` to it and to every process below it.
    SIGTERM for one that cleans up after itself (make deletes what it had half
    written), waited for up to ``STOP_WAIT_S``; SIGKILL for the rest."""
    with _LOCK:  # checked and started under the lock the stop takes: none slips past it
        if exits.interrupted():
            raise Stopped(f"{cmd[0]}: not started, interrupted")
        with exits.interrupts_deferred():  # a child started is a child the stop sees
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=cwd, env=env, text=text)
            _RUNNING[proc] = stop_with
            if exits.interrupted():  # the stop ran while Popen started it, before it was added
                del _RUNNING[proc]
                _stop_and_reap(proc, stop_with)
                raise Stopped(f"{cmd[0]}: stopped as it started, interrupted")
    try:
        yield proc
    except BaseException:
        _stop_and_reap(proc, stop_with)
        raise
    finally:
        with _LOCK:
            _RUNNING.pop(proc, None)


def run(cmd: list[str], *, cwd: Path | None = None, env=None, text: bool = False) -> subprocess.CompletedProcess:
    """``subprocess.run(cmd, capture_output=True)``, killed by an interrupt under
    :func:`tanspace.exits.guarded`."""
    with started(cmd, cwd=cwd, env=env, text=text) as proc:
        out, err = proc.communicate()
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def stop_running() -> None:
    """Stop every child :func:`started` started that is still running, and what runs below
    it; then send SIGTERM to every other process below this one (the compilers and
    simulators cocotb-test starts, which no handle here reaches)."""
    with _LOCK:
        for proc, sig in list(_RUNNING.items()):
            _stop(proc, sig)
        _signal(_descendants(os.getpid()), signal.SIGTERM)


exits.on_interrupt(stop_running)
