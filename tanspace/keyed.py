"""Registries keyed by name: the designs, the scenes, the test meshes."""

from __future__ import annotations

from typing import Protocol, TypeVar


class Named(Protocol):
    name: str


T = TypeVar("T", bound=Named)


def by_name(*entries: T) -> dict[str, T]:
    """``{entry.name: entry}`` in the given order; a name given twice is a bug in the
    registry (a dict comprehension would keep the last one silently), so it raises."""
    out: dict[str, T] = {}
    for entry in entries:
        if entry.name in out:
            raise ValueError(f"registry: the name {entry.name!r} is given twice")
        out[entry.name] = entry
    return out
