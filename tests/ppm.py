"""Reading PPM files back (P3 with any whitespace and comments, P6, other maximum values), to
check what Moviola writes; Moviola itself reads no PPM."""

from __future__ import annotations

from pathlib import Path

import numpy as np


class ImageFormatError(ValueError):
    """A file is not a readable image of the expected format."""


def _ppm_tokens(data: bytes, count: int, start: int) -> tuple[list[bytes], int]:
    """The first ``count`` whitespace-separated header tokens after ``start``, skipping comments."""
    tokens: list[bytes] = []
    i = start
    n = len(data)
    while len(tokens) < count:
        while i < n and data[i : i + 1].isspace():
            i += 1
        if i >= n:
            raise ImageFormatError("truncated PPM header")
        if data[i : i + 1] == b"#":
            while i < n and data[i : i + 1] not in (b"\n", b"\r"):
                i += 1
            continue
        j = i
        while j < n and not data[j : j + 1].isspace() and data[j : j + 1] != b"#":
            j += 1
        tokens.append(data[i:j])
        i = j
    return tokens, i


def decode_ppm(data: bytes) -> np.ndarray:
    """Read P3 (any whitespace, ``#`` comments) or P6 bytes into an ``(H, W, 3) uint8`` array."""
    magic = data[:2]
    if magic not in (b"P3", b"P6"):
        raise ImageFormatError("not a PPM file (expected P3 or P6)")
    (w_tok, h_tok, max_tok), end = _ppm_tokens(data, 3, 2)
    try:
        w, h, maxval = int(w_tok), int(h_tok), int(max_tok)
    except ValueError as exc:
        raise ImageFormatError("bad PPM header") from exc
    if w <= 0 or h <= 0 or not 0 < maxval < 65536:
        raise ImageFormatError(f"bad PPM size or maximum value: {w}x{h}, {maxval}")
    if magic == b"P6":
        width = 2 if maxval > 255 else 1
        raw = data[end + 1 : end + 1 + w * h * 3 * width]
        if len(raw) != w * h * 3 * width:
            raise ImageFormatError("truncated P6 pixel data")
        values = np.frombuffer(raw, dtype=">u2" if width == 2 else np.uint8).astype(np.int64)
    else:
        body = b" ".join(
            line.split(b"#", 1)[0] for line in data[end:].splitlines()
        )
        try:
            values = np.array(body.split(), dtype=np.int64)
        except ValueError as exc:
            raise ImageFormatError("non-numeric P3 pixel data") from exc
        if values.size < w * h * 3:
            raise ImageFormatError(f"P3 data has {values.size} values, expected {w * h * 3}")
        values = values[: w * h * 3]
    if maxval != 255:
        values = (values * 255 + maxval // 2) // maxval
    return np.clip(values, 0, 255).astype(np.uint8).reshape(h, w, 3)


def read_ppm(path: str | Path) -> np.ndarray:
    return decode_ppm(Path(path).read_bytes())
