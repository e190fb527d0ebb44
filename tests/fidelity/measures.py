"""The two measures by which a picture matches the course engine's (reference/README.md).

Input: two ``(H, W, 3) uint8`` images of one size, ours and the reference.
Knows: the README's rules, written plainly in NumPy. *Interior*: of the pixels whose 3×3
neighbourhood in the reference is one colour (the image border counts as that colour repeated),
the share within ±2 of the reference on every channel. *Outline*: of the drawn (non-black)
pixels of each image, the share that has a drawn pixel of the other image within one pixel
(3×3, so diagonals count); the smaller of the two shares. The course engine fills each span
including both ends, so its shapes may be a pixel fatter than ours; this measure allows exactly
that.
Output: shares in [0, 1]; where to find the reference scripts.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

PASS_SHARE = 0.995
CHANNEL_TOLERANCE = 2


def _neighbours(mask: np.ndarray) -> list[np.ndarray]:
    """The nine 3×3 shifts of ``mask: (H, W, ...)``, edges repeated outward."""
    h, w = mask.shape[:2]
    pad = [(1, 1), (1, 1)] + [(0, 0)] * (mask.ndim - 2)
    padded = np.pad(mask, pad, mode="edge")
    return [padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)]


def flat_pixels(reference: np.ndarray) -> np.ndarray:
    """``(H, W) bool``: the reference pixels whose 3×3 neighbourhood is one colour."""
    flat = np.ones(reference.shape[:2], dtype=bool)
    for shifted in _neighbours(reference):
        flat &= (shifted == reference).all(axis=-1)
    return flat


def interior_share(ours: np.ndarray, reference: np.ndarray) -> float:
    """Share of the reference's flat pixels where ours is within ±2 on every channel."""
    assert ours.shape == reference.shape, (ours.shape, reference.shape)
    flat = flat_pixels(reference)
    close = (np.abs(ours.astype(np.int16) - reference.astype(np.int16))
             <= CHANNEL_TOLERANCE).all(axis=-1)
    return float(close[flat].mean()) if flat.any() else 1.0


def _near_share(drawn: np.ndarray, other: np.ndarray) -> float:
    """Share of ``drawn`` pixels with an ``other`` pixel in their 3×3 neighbourhood."""
    if not drawn.any():
        return 1.0
    # Edge repetition cannot invent a drawn pixel: a border pixel's copy is itself.
    near = np.zeros_like(other)
    for shifted in _neighbours(other):
        near |= shifted
    return float((drawn & near).sum() / drawn.sum())


def outline_share(ours: np.ndarray, reference: np.ndarray) -> float:
    """The smaller share of drawn pixels of either image lying within 1 px of the other's."""
    assert ours.shape == reference.shape, (ours.shape, reference.shape)
    drawn_ours, drawn_ref = ours.any(axis=-1), reference.any(axis=-1)
    return min(_near_share(drawn_ours, drawn_ref), _near_share(drawn_ref, drawn_ours))


def reference_picture(script: Path) -> Path:
    """Where the course engine's picture of ``NAME.mdl`` is: ``NAME.course.png`` beside it."""
    return script.with_suffix(".course.png")


def reference_scripts(folders: Iterable[Path]) -> list[Path]:
    """Every ``*.mdl`` in ``folders`` (absent ones skipped), one per name: the first folder wins."""
    found: dict[str, Path] = {}
    for folder in folders:
        if folder.is_dir():
            for script in sorted(folder.glob("*.mdl")):
                found.setdefault(script.stem, script)
    return sorted(found.values(), key=lambda p: p.stem)
