"""diff.png (the heat map of |rtl - truth| with its colour bar) and
compare.png (the renders side by side, captioned), drawn with matplotlib."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tanspace.pyplot import pyplot

#: |difference| at which the heat map saturates, 8-bit LSB: 255 / DIFF_RANGE = amplification
DIFF_RANGE = 16


def diff_map(img: np.ndarray, ref: np.ndarray, rows: int = 512) -> np.ndarray:
    """Largest channel |difference| per pixel, in 8-bit LSB (uint8), ``rows`` image
    rows at a time so that the int16 temporaries stay small."""
    out = np.empty(img.shape[:2], dtype=np.uint8)
    for r in range(0, img.shape[0], rows):
        d = np.abs(img[r : r + rows].astype(np.int16) - ref[r : r + rows])
        out[r : r + rows] = np.maximum(np.maximum(d[..., 0], d[..., 1]), d[..., 2])
    return out


def _max_pool(d: np.ndarray, limit: int) -> np.ndarray:
    """Max-pool a heat map to at most ``limit`` on a side, so no difference goes missing."""
    k = max(1, -(-max(d.shape) // limit))
    if k == 1:
        return d
    h, w = (d.shape[0] // k) * k, (d.shape[1] // k) * k
    return d[:h, :w].reshape(h // k, k, w // k, k).max(axis=(1, 3))


def write_diff(path: Path, heat: np.ndarray, title: str) -> None:
    """The heat map ``heat`` (:func:`diff_map`) with its colour bar, titled."""
    plt = pyplot()
    # a figure at most 1280 pixels wide: a heat map beyond 2048 pixels is max-pooled first
    d = _max_pool(heat, 2048)
    h, w = d.shape
    fig, ax = plt.subplots(figsize=(6.4, 6.4 * h / w + 0.6), dpi=max(100, min(200, w // 4)))
    im = ax.imshow(d, cmap="inferno", vmin=0, vmax=DIFF_RANGE, interpolation="nearest")
    ax.set_axis_off()
    ax.set_title(
        f"{title}\nmax {int(d.max())} LSB; colours saturate at {DIFF_RANGE} LSB ({255 // DIFF_RANGE}x amplified)",
        fontsize=9,
    )
    bar = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.03)
    bar.set_label("|rtl - truth|, 8-bit LSB (max over R, G, B)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


#: the longest side of a compare.png panel, in pixels
THUMB_LIMIT = 512


def thumb_step(shape: tuple[int, ...], limit: int = THUMB_LIMIT) -> int:
    """k such that every k-th row and column of an image of ``shape`` (H, W, ...) is
    at most ``limit`` on a side: a panel is ``img[::k, ::k]``."""
    return max(1, -(-max(shape[:2]) // limit))


def _thumb(img: np.ndarray, limit: int = THUMB_LIMIT) -> np.ndarray:
    """Every k-th pixel, so that the side is at most ``limit`` (the panels are small)."""
    k = thumb_step(img.shape, limit)
    return img[::k, ::k]


def write_compare(path: Path, panels: list[tuple[str, np.ndarray]], diff: np.ndarray, caption: str) -> None:
    plt = pyplot()
    diff = _max_pool(diff, 512)
    panels = [(name, _thumb(img)) for name, img in panels]
    n = len(panels) + 1
    h, w = panels[0][1].shape[:2]
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.2 * h / w + 0.9), dpi=120)
    for ax, (name, img) in zip(axes, panels, strict=False):
        ax.imshow(img, interpolation="nearest")
        ax.set_title(name, fontsize=9)
        ax.set_axis_off()
    im = axes[-1].imshow(diff, cmap="inferno", vmin=0, vmax=DIFF_RANGE, interpolation="nearest")
    axes[-1].set_title(f"|rtl - truth| (0..{DIFF_RANGE} LSB)", fontsize=9)
    axes[-1].set_axis_off()
    fig.colorbar(im, ax=axes[-1], fraction=0.046, pad=0.03)
    fig.suptitle(caption, fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
