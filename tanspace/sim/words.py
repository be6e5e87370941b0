"""The stream-word codec: a core's input vectors as the words on its ``in_data``
port, and its ``out_data`` words back as components. One layout (the registry's
``blocks``: the W-bit components of the blocks in order, component 0 in the lowest
bits, then the one-bit blocks above them) serves the cocotb benches (Python ints,
one per vector) and the batch path (``$fread`` bytes in, ``$writememh`` hex lines out).
"""

from __future__ import annotations

import numpy as np

from tanspace.model.fixed import from_unsigned, to_unsigned
from tanspace.model.spec import Spec
from tanspace.registry import BLOCK_COMPONENTS, Design, Vectors

_HEX = np.frombuffer(b"0123456789abcdef", dtype=np.uint8)


class WordError(ValueError):
    """A dump of output words that is not what the core writes (X bits, ragged lines)."""


def fields(vectors: Vectors, design: Design, spec: Spec) -> list[tuple[np.ndarray, int]]:
    """The input word's fields, lowest first: (unsigned values (M,), width) each."""
    out = []
    for name in design.blocks:
        if BLOCK_COMPONENTS[name]:
            block = np.asarray(vectors[name], dtype=np.int64).reshape(-1, BLOCK_COMPONENTS[name])
            out += [(to_unsigned(block[:, k], spec.width), spec.width) for k in range(block.shape[1])]
    for name in design.blocks:
        if not BLOCK_COMPONENTS[name]:
            out.append((np.asarray(vectors[name], dtype=np.int64).reshape(-1) & 1, 1))
    return out


def _limbs(flds: list[tuple[np.ndarray, int]], total: int) -> np.ndarray:
    """The fields packed into little-endian 64-bit limbs, (M, ceil(total / 64))."""
    m = len(flds[0][0]) if flds else 0
    limbs = np.zeros((m, max(1, (total + 63) // 64)), dtype=np.uint64)
    lo = 0
    for vals, width in flds:
        u = vals.astype(np.uint64)
        j, off = divmod(lo, 64)
        limbs[:, j] |= u << np.uint64(off)
        if off + width > 64:  # the field straddles two limbs
            limbs[:, j + 1] |= u >> np.uint64(64 - off)
        lo += width
    return limbs


def input_bytes(vectors: Vectors, design: Design, spec: Spec) -> bytes:
    """The input words as ``$fread`` reads a memory: ceil(in_width / 8) bytes per vector,
    most significant byte first (the unused top bits of the first byte are 0)."""
    total = design.in_width(spec)
    limbs = _limbs(fields(vectors, design, spec), total)
    nbytes = (total + 7) // 8
    little = limbs.astype("<u8", copy=False).view(np.uint8).reshape(len(limbs), -1)
    return np.ascontiguousarray(little[:, nbytes - 1 :: -1]).tobytes()


def input_words(vectors: Vectors, design: Design, spec: Spec) -> list[int]:
    """The input words as Python ints, one per vector (the cocotb driver's)."""
    limbs = _limbs(fields(vectors, design, spec), design.in_width(spec))
    out = []
    for row in limbs.tolist():
        word = 0
        for j, limb in enumerate(row):
            word |= int(limb) << (64 * j)
        out.append(word)
    return out


def output_words(out_q: np.ndarray, spec: Spec) -> list[int]:
    """A' rows (int64 (M, 3) sQ1.FI) as the output words the core writes."""
    u = to_unsigned(np.asarray(out_q, dtype=np.int64), spec.width)
    return [sum(int(v) << (k * spec.width) for k, v in enumerate(row)) for row in u.tolist()]


def unpack_word(word: int, spec: Spec, count: int = 3) -> tuple[int, ...]:
    """An output word's components, signed (A'x first)."""
    mask = (1 << spec.width) - 1
    return tuple(int(from_unsigned(np.int64((word >> (k * spec.width)) & mask), spec.width)) for k in range(count))


def decode_hex(text: bytes, count: int, width: int) -> np.ndarray:
    """``$writememh`` lines of ``count`` signed ``width``-bit components, component 0
    lowest, to int64 (M, count); comment and address lines are skipped."""
    nhex = (count * width + 3) // 4
    if b"/" in text[:4096] or b"@" in text[:4096] or b"\r" in text[:4096]:
        lines = [ln.strip() for ln in text.split(b"\n")]
        text = b"\n".join(ln for ln in lines if ln and not ln.startswith((b"//", b"@"))) + b"\n"
    if not text.strip():
        return np.zeros((0, count), dtype=np.int64)
    raw = np.frombuffer(text, dtype=np.uint8)
    if raw.size % (nhex + 1):
        raise WordError(f"output dump: {raw.size} bytes is not a whole number of {nhex}-digit lines")
    chars = raw.reshape(-1, nhex + 1)
    if not (chars[:, nhex] == ord("\n")).all():
        raise WordError(f"output dump: lines are not {nhex} hex digits long")
    body = chars[:, :nhex]
    if nhex % 2:  # bytes.fromhex takes whole bytes: a leading 0 evens an odd count
        body = np.concatenate([np.full((len(body), 1), ord("0"), np.uint8), body], axis=1)
    try:
        if body.min() < ord("0"):  # whitespace, which bytes.fromhex would skip
            raise ValueError
        big = np.frombuffer(bytes.fromhex(body.tobytes().decode("ascii")), np.uint8).reshape(len(body), -1)
    except (UnicodeDecodeError, ValueError):
        raise WordError("output holds X or Z bits (non-hex digits in the dump)") from None
    nlimbs = (big.shape[1] + 7) // 8
    little = np.zeros((len(big), 8 * nlimbs), dtype=np.uint8)
    little[:, : big.shape[1]] = big[:, ::-1]  # most significant byte first -> little-endian limbs
    limbs = little.view("<u8")
    mask, half = np.uint64((1 << width) - 1), np.int64(1 << (width - 1))
    comps = np.empty((len(big), count), dtype=np.int64)
    for c in range(count):
        j, off = divmod(c * width, 64)
        part = limbs[:, j] >> np.uint64(off)
        if off + width > 64:
            part |= limbs[:, j + 1] << np.uint64(64 - off)
        comps[:, c] = (part & mask).view(np.int64)
    return (comps ^ half) - half  # two's complement of width bits


# ---- the AXI4-Stream face (hdl/ts_axis.v): byte-aligned lanes, AXI byte order ----------------------------


def lane_bytes(codes: np.ndarray, lane_bits: int) -> np.ndarray:
    """Signed codes (M, C) as C lanes of ``lane_bits`` bits each, two's complement
    (sign-extended), in AXI byte order: uint8 (M, C * lane_bits / 8), byte 0 holding
    tdata[7:0] (lane 0's lowest byte)."""
    codes = np.asarray(codes, dtype=np.int64)
    nb = lane_bits // 8
    if nb * 8 != lane_bits or nb > 8:
        raise ValueError(f"lane of {lane_bits} bits: expected a multiple of 8 up to 64")
    little = codes.astype("<i8").view(np.uint8).reshape(len(codes), codes.shape[1], 8)[:, :, :nb]
    return np.ascontiguousarray(little).reshape(len(codes), -1)


def axis_input_bytes(vectors: Vectors, design: Design, spec: Spec) -> np.ndarray:
    """The s_axis_tdata beats of ``vectors``: uint8 (M, axis_in_width / 8), AXI byte
    order: the components of the blocks in order, one sign-extended lane each, then the
    one-bit blocks, bit 0 of the byte lane above them first."""
    lane = design.axis_lane(spec)
    comps = [
        np.asarray(vectors[b], dtype=np.int64).reshape(-1, BLOCK_COMPONENTS[b])
        for b in design.blocks
        if BLOCK_COMPONENTS[b]
    ]
    out = [lane_bytes(np.concatenate(comps, axis=1), lane)]
    flags = [np.asarray(vectors[b], dtype=np.int64).reshape(-1) & 1 for b in design.blocks if not BLOCK_COMPONENTS[b]]
    if flags:
        word = sum(f << k for k, f in enumerate(flags))
        out.append(lane_bytes(word.reshape(-1, 1), 64)[:, : -(-len(flags) // 8)])
    return np.concatenate(out, axis=1)


def axis_output_bytes(out_q: np.ndarray, design: Design, spec: Spec) -> np.ndarray:
    """The m_axis_tdata beats the core writes for A' rows (int64 (M, 3) sQ1.FI):
    uint8 (M, axis_out_width / 8), each component sign-extended in its lane."""
    return lane_bytes(out_q, design.axis_lane(spec))


def axis_components(beats: np.ndarray, spec: Spec, lane_bits: int, count: int = 3) -> np.ndarray:
    """m_axis_tdata beats (uint8 (M, count * lane_bits / 8), AXI byte order) back to
    int64 (M, count) components: each lane's low W bits, signed."""
    nb = lane_bits // 8
    b = np.asarray(beats, dtype=np.uint8).reshape(len(beats), count, nb)
    padded = np.zeros((len(b), count, 8), dtype=np.uint8)
    padded[:, :, :nb] = b
    raw = padded.view("<u8").reshape(len(b), count)
    mask, half = np.uint64((1 << spec.width) - 1), np.int64(1 << (spec.width - 1))
    return ((raw & mask).view(np.int64) ^ half) - half
