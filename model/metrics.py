"""Error metrics between transformed vectors, and their summaries.

Angles are in degrees, lengths in the vectors' own units, LSB errors in output
LSB (2**-FI). Summaries give mean, p99, p99.9 and max, overall and per |Ny| band.
"""

from __future__ import annotations

import numpy as np

from . import rows

#: |Ny| bands of every per-band summary: [lo, hi), the last one closed.
BANDS: tuple[tuple[float, float], ...] = (
    (0.0, 0.5),
    (0.5, 0.9),
    (0.9, 0.99),
    (0.99, 0.999),
    (0.999, 1.0),
)


def band_label(lo: float, hi: float) -> str:
    return f"[{lo:g},{hi:g}" + ("]" if hi == BANDS[-1][1] else ")")


def angle_deg(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angle between the rows of u and v in degrees, via atan2(|u x v|, u.v) (stable
    at 0 and 180). NaN where either vector is zero or not finite."""
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    ang = np.degrees(np.arctan2(rows.norm(rows.cross(u, v)), rows.dot(u, v)))
    zero = (rows.dot(u, u) == 0) | (rows.dot(v, v) == 0)
    return np.where(zero | ~np.isfinite(ang), np.nan, ang)


def length_error(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """|u| - |v| per row."""
    return rows.norm(u) - rows.norm(v)


def lsb_error(u: np.ndarray, v: np.ndarray, lsb: float) -> np.ndarray:
    """Largest component difference per row, in LSB."""
    return np.abs(np.asarray(u, dtype=np.float64) - np.asarray(v, dtype=np.float64)).max(1) / lsb


def summarize(x: np.ndarray) -> dict[str, float]:
    """mean, p99, p99.9, max and count of the finite values (NaN counted apart)."""
    x = np.asarray(x, dtype=np.float64)
    ok = np.isfinite(x)
    vals = np.abs(x[ok])
    if vals.size == 0:
        return {"n": 0, "nan": int((~ok).sum()), "mean": np.nan, "p99": np.nan, "p999": np.nan, "max": np.nan}
    p99, p999 = np.percentile(vals, [99.0, 99.9])
    return {
        "n": int(vals.size),
        "nan": int((~ok).sum()),
        "mean": float(vals.mean()),
        "p99": float(p99),
        "p999": float(p999),
        "max": float(vals.max()),
    }


def band_index(ny: np.ndarray) -> np.ndarray:
    """Index into BANDS of each |Ny| (|Ny| > 1, non-unit normals, goes to the last)."""
    edges = np.array([b[1] for b in BANDS[:-1]])
    return np.searchsorted(edges, np.abs(np.asarray(ny, dtype=np.float64)), side="right")


def summarize_bands(x: np.ndarray, ny: np.ndarray) -> dict[str, dict[str, float]]:
    """``summarize`` overall (key ``all``) and per |Ny| band (keys like ``[0.9,0.99)``)."""
    x = np.asarray(x, dtype=np.float64)
    idx = band_index(ny)
    out = {"all": summarize(x)}
    for i, (lo, hi) in enumerate(BANDS):
        out[band_label(lo, hi)] = summarize(x[idx == i])
    return out


def format_bands(table: dict[str, dict[str, float]], unit: str, digits: int = 4) -> str:
    """A Markdown table of a ``summarize_bands`` result."""
    rows = [f"| abs(Ny) | n | mean {unit} | p99 | p99.9 | max |", "|---|---|---|---|---|---|"]
    for key, s in table.items():
        if s["n"] == 0:
            rows.append(f"| {key} | 0 | | | | |")
            continue
        rows.append(
            f"| {key} | {s['n']} | {s['mean']:.{digits}g} | {s['p99']:.{digits}g} | "
            f"{s['p999']:.{digits}g} | {s['max']:.{digits}g} |"
        )
    return "\n".join(rows)
