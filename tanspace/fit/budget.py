"""The output budget a fit holds a format to: how far its render may be from the reference.

Forms (``--budget``), keys separated by commas:

* ``lsb=N``: at most N levels (8-bit) between the core's shaded pixel and the reference's,
  in every channel;
* ``deg=X``: at most X degrees between the core's A' and the exact transform, for both
  vectors of a pixel (L' and H');
* ``p=P``: the bounds hold at P percent of the rendered pixels at least (default 100: every
  one); a pixel fails when it breaks any bound given;
* ``ref=tbn`` (the default) or ``ref=truth``: the reference image ``lsb`` is measured
  against: float TBN on the frame a renderer has (the core is to draw as the float
  shader it replaces draws), or the render's truth (the baker's decode on a mesh). On the
  map scenes the two are the same image.

Examples: ``lsb=1``, ``lsb=1,p=99.9``, ``deg=0.05``, ``lsb=2,deg=0.1,p=99``, ``lsb=1,ref=truth``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tanspace.model.metrics import angle_deg

FORMS = (
    "lsb=N (8-bit levels), deg=X (degrees of A'), p=P (percent of pixels, default 100), ref=tbn|truth (the image "
    "lsb is against: float TBN, the default, or the render's truth), e.g. lsb=1,p=99.9"
)
#: the images ``ref=`` names: tanspace.render.run's image of that name
REFS = {"tbn": "tbn_float", "truth": "truth"}


class BudgetError(ValueError):
    """A budget that is not one of the forms."""


@dataclass(frozen=True)
class Budget:
    """At most ``lsb`` 8-bit levels and ``deg`` degrees (None: not bounded) at ``p`` percent
    of the pixels."""

    lsb: int | None = None
    deg: float | None = None
    p: float = 100.0
    ref: str = "tbn"  # a key of REFS

    def allowed(self, pixels: int) -> int:
        """Pixels of ``pixels`` that may break the bounds: floor(pixels (100 - p) / 100)."""
        return math.floor(pixels * (100.0 - self.p) / 100.0 + 1e-9)

    @property
    def text(self) -> str:
        parts = [f"lsb={self.lsb}"] if self.lsb is not None else []
        if self.deg is not None:
            parts.append(f"deg={self.deg:g}")
        if self.p != 100.0:
            parts.append(f"p={self.p:g}")
        if self.ref != "tbn":
            parts.append(f"ref={self.ref}")
        return ",".join(parts)

    @property
    def image(self) -> str:
        """The render's image ``lsb`` is measured against."""
        return REFS[self.ref]

    def as_dict(self) -> dict[str, object]:
        return {"text": self.text, "lsb": self.lsb, "deg": self.deg, "p": self.p, "ref": self.ref}


def _value(text: str, fields: dict[str, str], key: str, convert, ok, expected: str):
    """``fields[key]`` converted and checked (None when absent); BudgetError naming it otherwise."""
    if key not in fields:
        return None
    try:
        value = convert(fields[key])
    except ValueError:
        value = None
    if value is None or not ok(value):
        raise BudgetError(f"budget {text!r}: {key}={fields[key]}: expected {expected}")
    return value


def parse_budget(text: str) -> Budget:
    """A Budget from ``lsb=1,p=99.9`` and the like; BudgetError naming the part that is not."""
    fields: dict[str, str] = {}
    for part in filter(None, (s.strip() for s in text.split(","))):
        key, sep, value = part.partition("=")
        key = key.strip()
        if not sep or key not in ("lsb", "deg", "p", "ref"):
            raise BudgetError(f"budget {text!r}: {part!r}: expected {FORMS}")
        if key in fields:
            raise BudgetError(f"budget {text!r}: {key} given twice")
        fields[key] = value.strip()
    if "lsb" not in fields and "deg" not in fields:
        raise BudgetError(f"budget {text!r}: bounds nothing; expected {FORMS}")
    lsb = _value(text, fields, "lsb", int, lambda v: 0 <= v <= 254, "a whole number of levels, 0..254")
    deg = _value(text, fields, "deg", float, lambda v: math.isfinite(v) and v > 0, "degrees above 0")
    p = _value(text, fields, "p", float, lambda v: 0 < v <= 100, "a percentage above 0, at most 100")
    p = 100.0 if p is None else p
    ref = fields.get("ref", "tbn")
    if ref not in REFS:
        raise BudgetError(f"budget {text!r}: ref={ref}: expected one of {', '.join(REFS)}")
    return Budget(lsb, deg, p, ref)


def pixel_errors(rgb: np.ndarray, ref: np.ndarray, out: np.ndarray, exact: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel: the largest channel difference in 8-bit levels between ``rgb`` and
    ``ref`` (uint8 (M, 3)), and the larger angle in degrees of its two vectors ``out``
    against ``exact`` ((2M, 3), L' and H' interleaved; an undefined angle, from a zero or
    non-finite vector, counts as 180)."""
    lsb = np.abs(rgb.astype(np.int16) - ref.astype(np.int16)).max(axis=1)
    ang = np.nan_to_num(angle_deg(out, exact), nan=180.0)
    return lsb, np.maximum(ang[0::2], ang[1::2])


def broken(budget: Budget, lsb: np.ndarray, deg: np.ndarray) -> np.ndarray:
    """The pixels that break ``budget``'s bounds (its percentile aside)."""
    bad = np.zeros(len(lsb), dtype=bool)
    if budget.lsb is not None:
        bad |= lsb > budget.lsb
    if budget.deg is not None:
        bad |= deg > budget.deg
    return bad


def figures(budget: Budget, lsb: np.ndarray, deg: np.ndarray, pixels: int | None = None) -> dict[str, object]:
    """``budget`` against per-pixel errors (:func:`pixel_errors`) of ``pixels`` rendered
    pixels (default: as many as given; fewer given: the count of broken ones so far):
    how many break the bounds, how many may, whether it holds, the largest errors and
    those at its percentile (the value at or above that share of the pixels)."""
    pixels = len(lsb) if pixels is None else pixels
    n_broken, allowed = int(broken(budget, lsb, deg).sum()), budget.allowed(pixels)
    return {
        "budget": budget.text,
        "pixels": pixels,
        "measured": len(lsb),
        "broken": n_broken,
        "allowed": allowed,
        "holds": n_broken <= allowed and len(lsb) == pixels,
        "max_lsb": int(lsb.max()) if len(lsb) else 0,
        "max_deg": float(deg.max()) if len(deg) else 0.0,
        "p_lsb": float(np.percentile(lsb, budget.p, method="higher")) if len(lsb) else 0.0,
        "p_deg": float(np.percentile(deg, budget.p, method="higher")) if len(deg) else 0.0,
    }
