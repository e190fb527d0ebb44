"""Comparing a picture with a reference, by the measures of the course engine's reference renders.

Input: two pictures of one size, A (a student's, or Moviola's) and B (the reference): image files
(PNG, PPM P3 or P6, anything Pillow reads) or MDL scripts, rendered first.
Knows: the measures (the reference README's):

- *interior*: of the pixels whose 3×3 neighbourhood in B is one colour (the border repeated
  outward), the share where A is within ±``CHANNEL_TOLERANCE`` of B on every channel;
- *outline*: of the drawn (non-black) pixels of each picture, the share with a drawn pixel of
  the other within one pixel (3×3); the smaller of the two shares;
- *differing pixels*: how many pixels differ by more than ±``CHANNEL_TOLERANCE`` on a channel.

A pair passes when both shares reach 1 − ``tolerance`` (99.5% by default). The picture of the
differences is A faded to a third, with the differing pixels red.
Output: ``Comparison``; the difference picture; ``PictureError`` for a picture that cannot be
had (unreadable, not an image, a script with errors), ``SizeError`` for two sizes.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from moviola.errors import MoviolaError
from moviola.settings import DIFF_TOLERANCE

CHANNEL_TOLERANCE = 2
DEFAULT_TOLERANCE = DIFF_TOLERANCE / 100  # the share of pixels either measure may miss
RED = np.array([255, 0, 0], dtype=np.uint8)
SCRIPT_SUFFIXES = ("", ".mdl")  # anything else is read as an image


class PictureError(MoviolaError):
    """A picture that cannot be had: the message says which file and why."""


class SizeError(MoviolaError):
    """Two pictures of different sizes."""


@dataclass(frozen=True)
class Comparison:
    """The measures of A against the reference B."""

    interior: float  # share in [0, 1]
    outline: float
    differing: int  # pixels
    pixels: int  # of the picture
    tolerance: float

    @property
    def passed(self) -> bool:
        return min(self.interior, self.outline) >= 1.0 - self.tolerance

    def line(self) -> str:
        """``interior 99.96%, outline 100.00%, 12 pixels differ (0.005%)``."""
        share = 100.0 * self.differing / self.pixels if self.pixels else 0.0
        return (f"interior {100 * self.interior:.2f}%, outline {100 * self.outline:.2f}%, "
                f"{self.differing} pixel{'s' * (self.differing != 1)} differ ({share:.3f}%)")


def _shifts(mask: np.ndarray) -> list[np.ndarray]:
    """The nine 3×3 neighbours of every pixel of ``mask (H, W, ...)``, the border repeated."""
    h, w = mask.shape[:2]
    padded = np.pad(mask, [(1, 1), (1, 1)] + [(0, 0)] * (mask.ndim - 2), mode="edge")
    return [padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)]


def close(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(H, W) bool``: A within ±``CHANNEL_TOLERANCE`` of B on every channel."""
    return np.asarray((np.abs(a.astype(np.int16) - b.astype(np.int16))
                       <= CHANNEL_TOLERANCE).all(axis=-1))


def interior_share(a: np.ndarray, b: np.ndarray) -> float:
    flat = np.ones(b.shape[:2], dtype=bool)
    for shifted in _shifts(b):
        flat &= (shifted == b).all(axis=-1)
    return float(close(a, b)[flat].mean()) if flat.any() else 1.0


def _near_share(drawn: np.ndarray, other: np.ndarray) -> float:
    if not drawn.any():
        return 1.0
    near = np.zeros_like(other)
    for shifted in _shifts(other):  # a border pixel's copy is itself: nothing is invented
        near |= shifted
    return float((drawn & near).sum() / drawn.sum())


def outline_share(a: np.ndarray, b: np.ndarray) -> float:
    drawn_a, drawn_b = np.asarray(a.any(axis=-1)), np.asarray(b.any(axis=-1))
    return min(_near_share(drawn_a, drawn_b), _near_share(drawn_b, drawn_a))


def compare(a: np.ndarray, b: np.ndarray, tolerance: float = DEFAULT_TOLERANCE) -> Comparison:
    """A ``(H, W, 3) uint8`` against the reference B of the same size (else ``SizeError``)."""
    if a.shape != b.shape:
        raise SizeError(f"the pictures differ in size: {a.shape[1]}x{a.shape[0]} and "
                        f"{b.shape[1]}x{b.shape[0]}")
    differing = int((~close(a, b)).sum())
    return Comparison(interior_share(a, b), outline_share(a, b), differing,
                      a.shape[0] * a.shape[1], tolerance)


def difference_picture(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A faded to a third, the pixels that differ from B (beyond the tolerance) red."""
    out = (a.astype(np.uint16) // 3).astype(np.uint8)
    out[~close(a, b)] = RED
    return out


def read_picture(path: Path) -> np.ndarray:
    """The image file ``path`` as ``(H, W, 3) uint8`` (an animated one: its first frame;
    transparency dropped), or ``PictureError``."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            return np.asarray(im.convert("RGB")).copy()
    except FileNotFoundError:
        raise PictureError(f"cannot read {path}: no such file") from None
    except IsADirectoryError:
        raise PictureError(f"cannot read {path}: is a folder, not a picture") from None
    except UnidentifiedImageError:
        raise PictureError(f"cannot read {path}: not an image Moviola can read (PNG, PPM, "
                           "GIF, JPEG, BMP, TGA, WebP …) nor an MDL script (.mdl)") from None
    except (OSError, ValueError, SyntaxError) as exc:  # a damaged file
        raise PictureError(f"cannot read {path}: {exc}") from None


def is_script(path: Path) -> bool:
    return path.suffix.lower() in SCRIPT_SUFFIXES


def found(paths: Iterable[Path], skip: Iterable[Path] = ()) -> list[Path]:
    """``paths``, each folder replaced by the scripts and pictures under it (sorted; hidden
    folders and files and the ``skip`` folders left out)."""
    skipped = {p.resolve() for p in skip}
    out: list[Path] = []
    for path in paths:
        if not path.is_dir():
            out.append(path)
            continue
        for inner in sorted(path.rglob("*")):
            rel = inner.relative_to(path).parts
            if (inner.is_file() and not any(part.startswith(".") for part in rel)
                    and not any(inner.resolve().is_relative_to(s) for s in skipped)
                    and (inner.suffix.lower() == ".mdl" or _looks_like_picture(inner))):
                out.append(inner)
    return out


def _looks_like_picture(path: Path) -> bool:
    from PIL import Image

    return path.suffix.lower() in Image.registered_extensions()
