"""A PNG written a band of rows at a time, so that a render's images are compressed
while its later bands are still being computed.

8-bit RGB or greyscale, no interlace, filter type 0 (None) on every row, zlib level
1: on the renders' smooth shading this is as small as Pillow's level-1 output, and
zlib releases the GIL while it compresses. The format is PNG (ISO/IEC 15948):
signature, IHDR, IDAT chunks, IEND, each chunk CRC-32 checked.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
COLOUR_TYPES = {1: 0, 3: 2}  # channels -> PNG colour type: greyscale, truecolour
LEVEL = 1


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


class PngStream:
    """``path`` as a width x height PNG of ``channels`` (1 or 3) 8-bit channels, fed
    top to bottom by :meth:`rows`; :meth:`close` checks that every row came."""

    def __init__(self, path: Path, width: int, height: int, channels: int) -> None:
        if channels not in COLOUR_TYPES:
            raise ValueError(f"{path}: {channels} channels; expected 1 (grey) or 3 (RGB)")
        self.path, self.width, self.height, self.channels = Path(path), width, height, channels
        self.written = 0
        self._z = zlib.compressobj(LEVEL)
        self._file = open(self.path, "wb")  # closed by close()
        ihdr = struct.pack(">IIBBBBB", width, height, 8, COLOUR_TYPES[channels], 0, 0, 0)
        self._file.write(SIGNATURE + _chunk(b"IHDR", ihdr))

    def rows(self, block: np.ndarray) -> None:
        """The next rows: uint8 (rows, width, channels), or (rows, width) for grey."""
        block = np.asarray(block, dtype=np.uint8).reshape(len(block), self.width * self.channels)
        if self.written + len(block) > self.height:
            raise ValueError(f"{self.path}: more than {self.height} rows")
        lines = np.zeros((len(block), 1 + block.shape[1]), dtype=np.uint8)  # filter byte 0, then the row
        lines[:, 1:] = block
        data = self._z.compress(lines.tobytes())
        if data:
            self._file.write(_chunk(b"IDAT", data))
        self.written += len(block)

    def close(self) -> None:
        try:
            if self.written != self.height:
                raise ValueError(f"{self.path}: {self.written} of {self.height} rows written")
            self._file.write(_chunk(b"IDAT", self._z.flush()) + _chunk(b"IEND", b""))
        finally:
            self._file.close()

    def __enter__(self) -> PngStream:
        return self

    def __exit__(self, *exc: object) -> None:
        if exc[0] is None:
            self.close()
        else:
            self._file.close()
