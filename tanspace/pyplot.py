"""matplotlib's pyplot on the Agg backend (files, no display), imported where a figure is
drawn: imported with the modules that draw, it cost every command line's start half a
second (`tanspace sim`, each step of `make check`)."""

from __future__ import annotations

from types import ModuleType


def pyplot() -> ModuleType:
    """``matplotlib.pyplot``, the Agg backend selected first."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
