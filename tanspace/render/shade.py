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

from tanspace.model import rows

ALBEDO = np.array([0.78, 0.55, 0.42])
ALBEDO_255 = 255.0 * ALBEDO
AMBIENT = 0.08
KD = 0.85
KS = 0.35
SHININESS_SQUARINGS = 5  # the specular power is taken by squaring
SHININESS = 2**SHININESS_SQUARINGS
BACKGROUND = np.array([24, 24, 28], dtype=np.uint8)
UNDEFINED = np.array([255, 0, 255], dtype=np.uint8)


def shade(n_map: np.ndarray, l_ts: np.ndarray, h_ts: np.ndarray) -> np.ndarray:
    """uint8 (M, 3) colours of the rendered pixels."""
    diffuse = np.maximum(rows.dot(n_map, l_ts), 0.0)
    spec = np.maximum(rows.dot(n_map, h_ts), 0.0)
    for _ in range(SHININESS_SQUARINGS):  # x^32 by squaring: a fifth of np.power's time
        spec *= spec
    spec[~(diffuse > 0)] = 0.0
    colour = ALBEDO_255[None, :] * (AMBIENT + KD * diffuse)[:, None]  # in 8-bit levels
    colour += (255.0 * KS) * spec[:, None]
    fin_l, fin_h = np.isfinite(l_ts), np.isfinite(h_ts)  # column by column: .all(1) is slow
    bad = ~(fin_l[:, 0] & fin_l[:, 1] & fin_l[:, 2] & fin_h[:, 0] & fin_h[:, 1] & fin_h[:, 2])
    colour[bad] = 0.0
    rgb = np.rint(np.clip(colour, 0.0, 255.0, out=colour)).astype(np.uint8)
    rgb[bad] = UNDEFINED
    return rgb


def to_image(mask: np.ndarray, rgb: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Place the rendered pixels (row-major order of ``mask``) on the background, in
    ``out`` (H, W, 3) uint8 when given."""
    img = np.empty((*mask.shape, 3), dtype=np.uint8) if out is None else out
    if mask.all():  # walls and floors: every pixel rendered, no scatter needed
        img.reshape(-1, 3)[:] = rgb
        return img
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
        if mask.all():
            a, b = img.reshape(-1, 3), ref.reshape(-1, 3)
        else:
            a, b = img[mask], ref[mask]
        d = np.abs(a.astype(np.int16) - b).astype(np.uint8)  # |difference| in LSB, 0..255
        hist = np.bincount(d.ravel(), minlength=256)  # the sums below are exact from it
        levels = np.arange(256, dtype=np.int64)
        self.n += d.size
        self.sq += int(hist @ (levels * levels))
        self.abs += int(hist @ levels)
        self.max = max(self.max, int(np.flatnonzero(hist)[-1]) if d.size else 0)
        self.over += int(((d[:, 0] > 1) | (d[:, 1] > 1) | (d[:, 2] > 1)).sum())
        self.pixels += len(d)

    def merge(self, other: ImageDiff) -> None:
        """Add the sums of ``other`` (another part of the same image)."""
        self.n += other.n
        self.sq += other.sq
        self.abs += other.abs
        self.max = max(self.max, other.max)
        self.over += other.over
        self.pixels += other.pixels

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
