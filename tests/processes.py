"""What the kill tests look for: the processes running a command line."""

from pathlib import Path


def processes(text: str, exact: bool = False) -> list[int]:
    """Pids whose command line contains ``text`` (``exact``: is ``text``); a zombie's is
    empty, so an ended process is not counted."""
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            line = cmdline.read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
        except OSError:
            continue
        if (line == text) if exact else (text in line):
            found.append(int(cmdline.parent.name))
    return found
