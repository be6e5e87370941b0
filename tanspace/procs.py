"""Child processes that an interrupt stops at once: a simulator, a synthesis or a
place-and-route run started from a pool's worker thread.

Ctrl-C or SIGTERM raises in the main thread, but the pool it unwinds through waits for
its workers, and they for their children: a batch of vectors or a seed of nextpnr held
the exit for minutes. :func:`run` starts children that :mod:`tanspace.exits` kills
before the exception unwinds, and starts none while an interrupt is under way."""

from __future__ import annotations

import subprocess
import threading
from pathlib import Path

from tanspace import exits

_LOCK = threading.RLock()  # re-entrant: the interrupt's stop runs in the main thread, wherever it is
_RUNNING: set[subprocess.Popen] = set()


class Stopped(Exception):
    """A child not started because an interrupt is under way (the interrupt is what the
    caller sees: this one ends a worker thread)."""


def run(cmd: list[str], *, cwd: Path | None = None, env=None, text: bool = False) -> subprocess.CompletedProcess:
    """``subprocess.run(cmd, capture_output=True)``, killed by an interrupt under
    :func:`tanspace.exits.guarded`."""
    with _LOCK:  # checked and started under the lock the stop takes: none slips past it
        if exits.interrupted():
            raise Stopped(f"{cmd[0]}: not started, interrupted")
        with exits.interrupts_deferred():  # a child started is a child the stop sees
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=cwd, env=env, text=text)
            _RUNNING.add(proc)
            if exits.interrupted():  # the stop ran while Popen started it, before it was added
                _RUNNING.discard(proc)
                proc.kill()
                proc.communicate()
                raise Stopped(f"{cmd[0]}: killed as it started, interrupted")
    try:
        out, err = proc.communicate()
    finally:
        with _LOCK:
            _RUNNING.discard(proc)
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def stop_running() -> None:
    """Kill every child :func:`run` started that is still running."""
    with _LOCK:
        for proc in _RUNNING:
            proc.kill()


exits.on_interrupt(stop_running)
