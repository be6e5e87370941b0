"""The exit codes every tanspace command keeps (``tanspace``, and the modules behind
the make targets), and the guard that keeps them for what a command does not catch.

0 success; 1 the check failed (RTL differs from the model, outputs lost or extra, a
proof refuted, a design that does not build); 2 bad input or usage, one line naming
the file, row or value; 130 interrupted (Ctrl-C or SIGTERM); 3 an internal error: the
traceback, then a line saying it is a bug.
"""

from __future__ import annotations

import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager

OK = 0
CHECK_FAILED = 1
BAD_INPUT = 2
INTERNAL_ERROR = 3
INTERRUPTED = 130

#: the codes above as ``tanspace --help`` ends with them
HELP = f"""exit codes:
  {OK}    success
  {CHECK_FAILED}    the check failed: RTL differs from the model, outputs lost or extra,
       a proof refuted, a design that does not build
  {BAD_INPUT}    bad input or usage: one line naming the file, row or value
  {INTERNAL_ERROR}    an internal error: the traceback, then a line saying it is a bug
  {INTERRUPTED}  interrupted (Ctrl-C or SIGTERM)"""


def internal_error(name: str, exc: BaseException) -> int:
    """Print the traceback of ``exc`` and the line saying it is a bug; the code."""
    traceback.print_exception(exc)
    print(
        f"{name}: internal error ({type(exc).__name__}): a bug in tanspace; please report it with the traceback above",
        file=sys.stderr,
    )
    return INTERNAL_ERROR


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the main thread is, so that every cleanup a Ctrl-C runs
    (temporary folders, half-written scene folders) runs for it too."""


#: what an interrupt stops before it unwinds (tanspace.procs: the children that worker
#: threads wait for, which would otherwise hold the exit until they end)
_ON_INTERRUPT: list[Callable[[], None]] = []
_INTERRUPTED = threading.Event()  # from the signal until guarded returns
_DEFERRING = [0]  # the main thread's depth in interrupts_deferred
_PENDING: list[type[KeyboardInterrupt]] = []  # what arrived there, raised at its end


def interrupted() -> bool:
    """Whether Ctrl-C or SIGTERM arrived and :func:`guarded` has not yet returned."""
    return _INTERRUPTED.is_set()


def on_interrupt(stop: Callable[[], None]) -> None:
    """Have ``stop()`` run, in the main thread, when Ctrl-C or SIGTERM arrives under
    :func:`guarded`, before the exception unwinds."""
    if stop not in _ON_INTERRUPT:
        _ON_INTERRUPT.append(stop)


def _stop_all() -> None:
    _INTERRUPTED.set()
    for stop in _ON_INTERRUPT:
        stop()


@contextmanager
def interrupts_deferred() -> Iterator[None]:
    """In the main thread, an interrupt that arrives inside the block runs its stops at
    once and raises at the block's end (tanspace.procs: raised inside Popen, it would lose
    the child it had just started). Elsewhere it does nothing: handlers run in the main
    thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _DEFERRING[0] += 1
    try:
        yield
    finally:
        _DEFERRING[0] -= 1
        if not _DEFERRING[0] and _PENDING:
            kind = _PENDING[0]
            _PENDING.clear()
            raise kind


def _raise_or_defer(kind: type[KeyboardInterrupt]) -> None:
    _stop_all()
    if _DEFERRING[0]:
        _PENDING.append(kind)
        return
    raise kind


def _terminated(signum: int, frame: object) -> None:
    _raise_or_defer(Terminated)


def _interrupted(signum: int, frame: object) -> None:
    _raise_or_defer(KeyboardInterrupt)


def guarded(name: str, main: Callable[[], int]) -> int:
    """``main()``'s code; Ctrl-C or SIGTERM is one line and 130, an uncaught
    exception a bug (3). ``SystemExit`` (argparse's usage errors: 2) passes through."""
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminated) if in_main else None
    # Ctrl-C keeps Python's meaning, with the stops first (not where SIGINT is ignored)
    own_sigint = in_main and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if own_sigint:
        signal.signal(signal.SIGINT, _interrupted)
    try:
        return main()
    except KeyboardInterrupt as exc:
        print(f"{name}: {'terminated' if isinstance(exc, Terminated) else 'interrupted'}", file=sys.stderr)
        return INTERRUPTED
    except Exception as exc:  # the last handler: what no command catches is a bug
        return internal_error(name, exc)
    finally:
        _INTERRUPTED.clear()
        _PENDING.clear()
        if in_main:
            signal.signal(signal.SIGTERM, previous)
        if own_sigint:
            signal.signal(signal.SIGINT, signal.default_int_handler)
