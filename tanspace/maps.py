"""Tangent-space normal maps: loading (8- and 16-bit RGB, PNG or JPEG), from a
height map, and the built-in default made in code.

A normal map here is float64 (H, W, 3), unit vectors in tangent space,
OpenGL convention: x right (u), y up (v, towards the top row), z out of the
surface. Row 0 is the top of the image.
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError


class MapError(ValueError):
    """A normal or height map that cannot be used; the message names the file."""


# ---- 16-bit PNG -------------------------------------------------------------------
# Pillow opens 16-bit RGB PNGs as 8-bit RGB, silently dropping the low byte, so
# 16-bit truecolour PNGs are decoded here.


def _png_header(data: bytes) -> tuple[int, int, int, int, int] | None:
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        return None
    w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", data[16:29])
    return w, h, depth, ctype, interlace


def _unfilter(raw: bytes, w: int, h: int, bpp: int) -> np.ndarray:
    """Undo the PNG row filters (None, Sub, Up, Average, Paeth) of ``h`` rows of ``w``
    pixels of ``bpp`` bytes, vectorised: a pixel depends only on its left, upper and
    upper-left neighbours, so every anti-diagonal (x + y constant) is decoded at once,
    in w + h - 1 steps, each row with its own filter."""
    stride = w * bpp
    rows = np.frombuffer(raw, dtype=np.uint8)
    if rows.size != h * (stride + 1):
        raise ValueError(f"image data holds {rows.size} bytes, expected {h * (stride + 1)}")
    rows = rows.reshape(h, stride + 1)
    kinds = rows[:, 0]
    if (kinds > 4).any():
        y = int(np.flatnonzero(kinds > 4)[0])
        raise ValueError(f"row {y}: unknown PNG filter {kinds[y]}")
    if (kinds <= 2).all():  # None, Sub and Up only (what most encoders write): a row at a time
        return _unfilter_rows(rows, kinds, w, bpp)
    # int16 holds every intermediate (a + b - c is at most 510 in size) at half int32's traffic
    line = rows[:, 1:].reshape(h, w, bpp).astype(np.int16)
    out = np.zeros((h + 1, w + 1, bpp), dtype=np.int16)  # a row and a column of zeros before the image
    for k in range(h + w - 1):
        ys = np.arange(max(0, k - w + 1), min(h - 1, k) + 1)
        xs = k - ys
        a, b, c = out[ys + 1, xs], out[ys, xs + 1], out[ys, xs]  # left, up, upper left
        kind = kinds[ys][:, None]
        p = a + b - c
        pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
        paeth = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
        pred = np.select([kind == 1, kind == 2, kind == 3, kind == 4], [a, b, (a + b) >> 1, paeth], 0)
        out[ys + 1, xs + 1] = (line[ys, xs] + pred) & 0xFF
    return out[1:, 1:].reshape(h, stride).astype(np.uint8)


def _unfilter_rows(rows: np.ndarray, kinds: np.ndarray, w: int, bpp: int) -> np.ndarray:
    """Rows filtered with None (0), Sub (1) or Up (2) only: Sub is a running sum along
    the row (mod 256, per byte of a pixel), Up adds the row above."""
    h = len(rows)
    out = rows[:, 1:].copy()
    if not kinds.any():
        return out
    prev = np.zeros(w * bpp, dtype=np.uint8)
    for y in range(h):
        if kinds[y] == 1:
            out[y] = (np.cumsum(out[y].reshape(w, bpp), axis=0, dtype=np.uint32) & 0xFF).reshape(-1)
        elif kinds[y] == 2:
            out[y] += prev  # uint8: wraps mod 256
        prev = out[y]
    return out


def read_png16(path: Path, data: bytes) -> np.ndarray:
    """A 16-bit RGB or RGBA PNG as uint16 (H, W, 3); alpha dropped."""
    w, h, _depth, ctype, interlace = _png_header(data)
    if interlace:
        raise MapError(f"{path}: interlaced 16-bit PNG is not supported; save it non-interlaced")
    chans = {2: 3, 6: 4}[ctype]
    idat, pos = [], 8
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        if kind == b"IDAT":
            idat.append(data[pos + 8 : pos + 8 + length])
        pos += 12 + length
    try:
        raw = zlib.decompress(b"".join(idat))
        pix = _unfilter(raw, w, h, 2 * chans)
    except (zlib.error, ValueError) as exc:
        raise MapError(f"{path}: corrupt PNG data ({exc})") from None
    return pix.reshape(h, w * chans, 2).view(">u2").reshape(h, w, chans)[:, :, :3].astype(np.uint16)


def write_png16(path: Path, rgb16: np.ndarray) -> None:
    """Write uint16 (H, W, 3) as a 16-bit RGB PNG (filter 0), for tests and exports."""
    Path(path).write_bytes(png16_bytes(rgb16))


def png16_bytes(rgb16: np.ndarray) -> bytes:
    """uint16 (H, W, 3) as the bytes of a 16-bit RGB PNG (filter 0)."""
    h, w, _ = rgb16.shape
    body = np.asarray(rgb16, dtype=">u2").reshape(h, w * 3)
    raw = b"".join(b"\x00" + body[y].tobytes() for y in range(h))

    def chunk(kind: bytes, payload: bytes) -> bytes:
        crc = zlib.crc32(kind + payload) & 0xFFFFFFFF
        return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")


# ---- loading ----------------------------------------------------------------------


#: the most texels a map may have: a render holds the decoded map (24 bytes a texel)
#: and its four 8-bit images; larger maps are refused before decoding
MAX_MAP_TEXELS = 8192 * 8192


def _check_size(path: Path, w: int, h: int) -> None:
    if w * h > MAX_MAP_TEXELS:
        raise MapError(
            f"{path}: {w} x {h} texels: more than the {MAX_MAP_TEXELS:,} (8192 x 8192) a render holds in "
            "memory; expected a smaller map (scale it down first)"
        )


def _open(path: Path, data: bytes | None = None) -> tuple[Image.Image | None, np.ndarray | None]:
    """(Pillow image, or uint16 RGB for 16-bit PNGs) of the file ``path``, or of
    ``data`` (an image embedded in another file; ``path`` then names it); the size is
    checked from the header, before anything is inflated."""
    if data is None:
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            raise MapError(f"{path}: no such file") from None
        except OSError as exc:
            raise MapError(f"{path}: cannot read ({exc.strerror})") from None
    head = _png_header(data)
    if head:
        _check_size(path, head[0], head[1])
    if head and head[2] == 16 and head[3] in (2, 6):
        return None, read_png16(path, data)
    try:
        im = Image.open(io.BytesIO(data))
        _check_size(path, *im.size)
        im.load()
    except Image.DecompressionBombError:
        raise MapError(
            f"{path}: larger than Pillow will decode safely; expected at most {MAX_MAP_TEXELS:,} texels"
        ) from None
    except UnidentifiedImageError:
        raise MapError(f"{path}: not an image Pillow can read (expected PNG or JPEG)") from None
    except (OSError, SyntaxError, ValueError) as exc:
        raise MapError(f"{path}: corrupt image ({exc})") from None
    return im, None


#: map rows decoded at a time: the float64 temporaries stay small whatever the map's size
DECODE_ROWS = 256


def encode_normals16(n: np.ndarray) -> np.ndarray:
    """Unit normals (float, any shape ending in 3) as 16-bit codes, the inverse of
    :func:`decode_normals` at ``full_scale`` 65535 (components clipped to [-1, 1])."""
    return np.rint((np.clip(n, -1.0, 1.0) + 1.0) * (65535 / 2)).astype(np.uint16)


def decode_normals(rgb: np.ndarray, full_scale: int, directx: bool = False, scale: float = 1.0) -> np.ndarray:
    """Codes in [0, full_scale] to unit tangent-space normals (OpenGL +Y up;
    ``directx`` flips Y; ``scale`` multiplies X and Y before normalising, as glTF's
    normalTexture.scale and MTL's -bm do), DECODE_ROWS rows at a time."""
    if rgb.ndim == 3 and len(rgb) > DECODE_ROWS:
        out = np.empty(rgb.shape, dtype=np.float64)
        for r in range(0, len(rgb), DECODE_ROWS):
            out[r : r + DECODE_ROWS] = decode_normals(rgb[r : r + DECODE_ROWS], full_scale, directx, scale)
        return out
    n = rgb.astype(np.float64) / full_scale * 2.0 - 1.0
    if directx:
        n[..., 1] = -n[..., 1]
    if scale != 1.0:
        n[..., :2] *= scale
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    return np.where(norm > 0, n / np.where(norm > 0, norm, 1.0), np.array([0.0, 0.0, 1.0]))


#: a texel is a valid tangent-space normal when its decoded length is within this of 1
#: (8-bit codes alone are off by up to about 0.007) and it points out of the surface
UNIT_TOLERANCE = 0.1


def invalid_texels(rgb: np.ndarray, full_scale: int) -> int:
    """Texels that are not tangent-space normals: decoded length off 1 by more than
    UNIT_TOLERANCE (black background texels among them), or z <= 0."""
    if rgb.ndim == 3 and len(rgb) > DECODE_ROWS:
        return sum(invalid_texels(rgb[r : r + DECODE_ROWS], full_scale) for r in range(0, len(rgb), DECODE_ROWS))
    n = rgb.astype(np.float32) * np.float32(2.0 / full_scale) - np.float32(1.0)  # float32: a count, not a value
    bad = np.abs(np.sqrt(np.einsum("...k,...k->...", n, n)) - 1.0) > UNIT_TOLERANCE
    return int((bad | (n[..., 2] <= 0)).sum())


class CodedMap:
    """A normal map kept as its 8- or 16-bit codes (3 or 6 bytes a texel, not the 24
    of float64 normals) and decoded where it is read: indexing it (rows, or gathered
    texels) gives what indexing the decoded map would, texel for texel."""

    def __init__(self, codes: np.ndarray, full_scale: int, directx: bool, scale: float = 1.0) -> None:
        self.codes, self.full_scale, self.directx, self.scale = codes, full_scale, directx, scale
        self.shape = codes.shape

    def __getitem__(self, key) -> np.ndarray:
        return decode_normals(self.codes[key], self.full_scale, self.directx, self.scale)

    def decoded(self) -> np.ndarray:
        """The whole map, float64 (H, W, 3)."""
        return decode_normals(self.codes, self.full_scale, self.directx, self.scale)


def load_normal_map(path: Path, directx: bool = False) -> np.ndarray:
    """An 8- or 16-bit RGB(A) normal map as unit normals (H, W, 3)."""
    return load_normal_map_checked(path, directx)[0].decoded()


def load_normal_map_checked(
    path: Path, directx: bool = False, data: bytes | None = None, scale: float = 1.0, count_invalid: bool = True
) -> tuple[CodedMap, int]:
    """The map, still coded (:class:`CodedMap`), and how many of its texels are not
    valid normals (:func:`invalid_texels`; 0 without ``count_invalid``); those are
    normalised as they are. ``data``: the image's bytes when it is embedded in another
    file (``path`` names it)."""
    path = Path(path)
    im, rgb16 = _open(path, data)
    count = invalid_texels if count_invalid else (lambda _rgb, _fs: 0)
    if rgb16 is not None:
        return CodedMap(rgb16, 65535, directx, scale), count(rgb16, 65535)
    mode = im.mode
    if mode in ("RGBA", "LA", "PA") or (mode == "P" and "transparency" in im.info):
        rgba = np.asarray(im.convert("RGBA"))
        flat_rgb = (rgba[..., :3] == rgba[0, 0, :3]).all()
        if flat_rgb and not (rgba[..., 3] == rgba[0, 0, 3]).all():
            raise MapError(f"{path}: mode {mode}: the only varying channel is alpha; expected normals in RGB")
    if mode in ("LA", "PA"):
        raise MapError(f"{path}: mode {mode}: grey plus alpha; expected an RGB normal map (or pass it as --height)")
    if mode in ("RGB", "RGBA", "RGBX", "P", "CMYK", "YCbCr"):
        rgb = np.asarray(im if mode == "RGB" else im.convert("RGB"))
        return CodedMap(rgb, 255, directx, scale), count(rgb, 255)
    if mode in ("L", "I;16", "I;16B", "I;16L", "I", "F", "1"):
        raise MapError(f"{path}: mode {mode}: one channel; expected an RGB normal map (a height map goes to --height)")
    raise MapError(f"{path}: mode {mode}: expected an 8- or 16-bit RGB normal map")


def load_height(path: Path) -> np.ndarray:
    """A height map as float64 (H, W) in [0, 1] (luminance of any image)."""
    path = Path(path)
    im, rgb16 = _open(path)
    if rgb16 is not None:
        return rgb16.astype(np.float64).mean(-1) / 65535.0
    if im.mode in ("I;16", "I;16B", "I"):
        return np.asarray(im, dtype=np.float64) / 65535.0
    if im.mode == "A":
        raise MapError(f"{path}: mode A: an alpha-only image has no height; expected grey or RGB")
    return np.asarray(im.convert("L"), dtype=np.float64) / 255.0


def normals_from_height(height: np.ndarray, strength: float) -> np.ndarray:
    """Unit normals from a height field (rows down = -v), central differences,
    wrapping at the edges; ``strength`` scales the slopes (height units per texel)."""
    if not np.isfinite(strength) or strength <= 0:
        raise MapError(f"height strength {strength}: expected a positive number")
    dh_du = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * 0.5
    dh_dv = -(np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) * 0.5  # v grows upwards
    with np.errstate(over="ignore", invalid="ignore"):
        n = np.stack([-strength * dh_du, -strength * dh_dv, np.ones_like(height)], axis=-1)
        norm = np.linalg.norm(n, axis=-1, keepdims=True)
        n = n / norm
    finite = np.isfinite(n).all(-1) & np.isfinite(norm[..., 0])
    if not finite.all():
        bad = np.argwhere(~finite)[0]
        raise MapError(
            f"height strength {strength:g}: the slopes overflow (texel row {bad[0]}, column {bad[1]} has no "
            "finite normal); expected a smaller --strength"
        )
    return n


# ---- the built-in default ------------------------------------------------------------


def default_height(width: int = 256, height: int = 256, seed: int = 7) -> np.ndarray:
    """Bricks: rounded bricks in running bond, mortar grooves, a little grain."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    rows = 8
    bh = height / rows
    bw = width / 4
    row = np.floor(y / bh)
    xs = x + (row % 2) * bw / 2
    fx = (xs % bw) / bw
    fy = (y % bh) / bh
    edge = np.minimum(np.minimum(fx, 1 - fx) * bw, np.minimum(fy, 1 - fy) * bh)  # texels to the mortar
    mortar = 1.5
    bevel = 4.0
    h = np.clip((edge - mortar) / bevel, 0.0, 1.0)
    h = np.sin(h * np.pi / 2) ** 2  # rounded bevel
    rng = np.random.default_rng(seed)
    grain = rng.normal(0.0, 1.0, size=(height, width))
    kernel = np.ones(3) / 3
    grain = np.apply_along_axis(lambda r: np.convolve(r, kernel, "same"), 1, grain)
    return h * 0.9 + 0.03 * grain


def default_map(width: int = 256, height: int = 256) -> np.ndarray:
    return normals_from_height(default_height(width, height), strength=6.0)


def bilinear_taps(shape: tuple[int, ...], u: np.ndarray, v: np.ndarray):
    """The four texels a bilinear sample at (u right, v up; both wrap) reads, and their
    weights: ((y0, y1), (x0, x1)) index arrays and (fx, fy) in [0, 1)."""
    h, w = shape[:2]
    x = (np.asarray(u) % 1.0) * w - 0.5
    y = (1.0 - np.asarray(v) % 1.0) * h - 0.5
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = x - x0, y - y0
    return ((y0 % h, (y0 + 1) % h), (x0 % w, (x0 + 1) % w)), (fx, fy)


def sample_bilinear(nmap: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Sample unit normals at texture coordinates (u right, v up; both wrap),
    bilinearly, renormalised."""
    ((y0, y1), (x0, x1)), (fx, fy) = bilinear_taps(nmap.shape, u, v)
    fx, fy = fx[..., None], fy[..., None]
    n = (
        nmap[y0, x0] * (1 - fx) * (1 - fy)
        + nmap[y0, x1] * fx * (1 - fy)
        + nmap[y1, x0] * (1 - fx) * fy
        + nmap[y1, x1] * fx * fy
    )
    return n / np.linalg.norm(n, axis=-1, keepdims=True)
