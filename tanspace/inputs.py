"""The user-input errors every command shares: :class:`InputError` (exit 2, one line)
and the check that an output path can be written, before any work."""

from __future__ import annotations

import tempfile
from pathlib import Path


class InputError(ValueError):
    """Bad user input: the message is one line naming the file, row or value."""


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
