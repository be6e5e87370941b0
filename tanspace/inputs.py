"""The user-input errors every command shares: :class:`InputError` (exit 2, one line),
the check that an output path can be written, before any work, and the integer options'
lower bounds (:func:`int_at_least`, refused by argparse: one line, exit 2)."""

from __future__ import annotations

import argparse
import tempfile
from collections.abc import Callable
from pathlib import Path


class InputError(ValueError):
    """Bad user input: the message is one line naming the file, row or value."""


def int_at_least(low: int) -> Callable[[str], int]:
    """An argparse ``type``: an integer of at least ``low``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < low:
            want = "a non-negative integer" if low == 0 else f"an integer of at least {low}"
            raise argparse.ArgumentTypeError(f"{text}: expected {want}")
        return value

    return parse


def writable_target(path: Path, what: str, folder: bool = False) -> None:
    """Raise :class:`InputError` unless ``path`` can be written as a file (or, with
    ``folder``, used as a folder): checked before any work."""
    if path.exists() and path.is_dir() != folder:
        raise InputError(f"{what} {path}: exists and is {'not ' if folder else ''}a folder")
    parent = path if folder and path.exists() else path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"{what} {path}: cannot write under {parent} (not a folder)")
    try:  # a probe, not os.access: root passes that everywhere, /proc and read-only mounts included
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as exc:
        raise InputError(f"{what} {path}: cannot write under {parent} ({exc.strerror})") from None
