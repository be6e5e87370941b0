"""Shading in tangent space and the image statistics.

Lambert plus Blinn-Phong with the map's normal ``n`` and the transformed light
and half vectors ``L'``, ``H'`` (both from the engine under test)::

    diffuse  = max(n . L', 0)
    specular = max(n . H', 0)^SHININESS, where diffuse > 0
    colour   = ALBEDO (AMBIENT + KD diffuse) + KS specular, clipped, 8-bit

No renormalisation of L', H': the image shows what the datapath delivers.
Non-finite vectors (float formula (9) at its exact pole) are painted magenta.
"""

from __future__ import annotations

import numpy as np

ALBEDO = np.array([0.78, 0.55, 0.42])
AMBIENT = 0.08
KD = 0.85
KS = 0.35
SHININESS = 32.0
BACKGROUND = np.array([24, 24, 28], dtype=np.uint8)
UNDEFINED = np.array([255, 0, 255], dtype=np.uint8)


def shade(n_map: np.ndarray, l_ts: np.ndarray, h_ts: np.ndarray) -> np.ndarray:
    """uint8 (M, 3) colours of the rendered pixels."""
    ndl = (n_map * l_ts).sum(1)
    ndh = (n_map * h_ts).sum(1)
    diffuse = np.clip(ndl, 0.0, None)
    with np.errstate(invalid="ignore"):
        spec = np.where(diffuse > 0, np.clip(ndh, 0.0, None) ** SHININESS, 0.0)
    colour = ALBEDO[None, :] * (AMBIENT + KD * diffuse)[:, None] + KS * spec[:, None]
    bad = ~(np.isfinite(l_ts).all(1) & np.isfinite(h_ts).all(1))
    colour[bad] = 0.0
    rgb = np.rint(np.clip(colour, 0.0, 1.0) * 255.0).astype(np.uint8)
    rgb[bad] = UNDEFINED
    return rgb


def to_image(mask: np.ndarray, rgb: np.ndarray) -> np.ndarray:
    """Place the rendered pixels (row-major order of ``mask``) on the background."""
    img = np.empty((*mask.shape, 3), dtype=np.uint8)
    img[:] = BACKGROUND
    img[mask] = rgb
    return img


def psnr_text(psnr: float | None, spec: str = ".1f") -> str:
    """A PSNR in dB for text: ``None`` (identical images) is "inf"."""
    return "inf" if psnr is None else format(psnr, spec)


class ImageDiff:
    """The 8-bit comparison of an image with its reference over the rendered pixels,
    accumulated part by part (a render's row bands) in exact integer sums, so the
    result does not depend on how the image was split."""

    def __init__(self) -> None:
        self.n = self.sq = self.abs = self.max = self.over = self.pixels = 0

    def add(self, img: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> None:
        d = np.abs(img[mask].astype(np.int64) - ref[mask].astype(np.int64))
        self.n += d.size
        self.sq += int((d * d).sum())
        self.abs += int(d.sum())
        self.max = max(self.max, int(d.max()) if d.size else 0)
        self.over += int((d.max(1) > 1).sum()) if d.size else 0
        self.pixels += len(d)

    def stats(self) -> dict[str, float | None]:
        mse = self.sq / self.n if self.n else 0.0
        return {
            "psnr_db": None if mse == 0 else float(10 * np.log10(255.0**2 / mse)),
            "max_abs_lsb": self.max,
            "mean_abs_lsb": self.abs / self.n if self.n else 0.0,
            "frac_gt_1lsb": self.over / self.pixels if self.pixels else 0.0,
        }


def image_stats(img: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> dict[str, float | None]:
    """8-bit comparison over the rendered pixels: PSNR (None for identical images:
    null in stats.json, "inf" in text), max and mean |difference| in LSB, and the
    fraction of pixels with a channel more than 1 LSB off."""
    diff = ImageDiff()
    diff.add(img, ref, mask)
    return diff.stats()
