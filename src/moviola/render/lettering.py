"""Text on pictures: the captions of a build-up's frames and the legend of the lines view.

Input: an image ``(H, W, 3) uint8``; a caption, or legend entries (a colour and a text each).
Knows: the font, Pillow's own (Aileron Regular, shipped inside Pillow and drawn by its FreeType:
no system font is looked for), its size for a picture's width, how a text is cut to fit
(``…``), where a legend goes (the corner where it hides the fewest drawn pixels).
Output: a new image with a caption band under the picture; a legend drawn into an image.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

CAPTION_BACKGROUND = (32, 32, 32)
TEXT = (255, 255, 255)
PAD = 5


@functools.lru_cache(maxsize=8)
def font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Pillow's bundled font at ``size`` pixels."""
    return ImageFont.load_default(size=size)


def font_size(width: int) -> int:
    """A size that reads well on a picture ``width`` pixels wide (11 to 16)."""
    return max(11, min(16, width // 32))


def fitted(text: str, face: ImageFont.FreeTypeFont | ImageFont.ImageFont, width: float) -> str:
    """``text`` cut (ending ``…``) to at most ``width`` pixels in ``face``."""
    if face.getlength(text) <= width:
        return text
    lo, hi = 0, len(text)
    while lo < hi:  # the longest prefix that fits with the ellipsis
        mid = (lo + hi + 1) // 2
        if face.getlength(text[:mid] + "…") <= width:
            lo = mid
        else:
            hi = mid - 1
    return text[:lo] + "…"


def captioned(image: np.ndarray, caption: str) -> np.ndarray:
    """``image`` with a band under it holding ``caption`` on one line: ``(H + band, W, 3)``."""
    height, width = image.shape[:2]
    face = font(font_size(width))
    band = round(face.size * 1.25) + 2 * PAD if hasattr(face, "size") else 24
    out = Image.new("RGB", (width, height + band), CAPTION_BACKGROUND)
    out.paste(Image.fromarray(np.ascontiguousarray(image[..., :3])), (0, 0))
    ImageDraw.Draw(out).text((PAD, height + PAD), fitted(caption, face, width - 2 * PAD),
                             fill=TEXT, font=face)
    return np.asarray(out)


def _corner(drawn: np.ndarray, box_w: int, box_h: int) -> tuple[int, int]:
    """The (left, top) of the corner box of ``box_w`` x ``box_h`` that covers the fewest
    ``drawn`` pixels (the first such: top left, top right, bottom left, bottom right)."""
    height, width = drawn.shape
    corners = [(0, 0), (width - box_w, 0), (0, height - box_h), (width - box_w, height - box_h)]
    return min(corners, key=lambda c: int(drawn[c[1]:c[1] + box_h, c[0]:c[0] + box_w].sum()))


def draw_legend(image: np.ndarray, entries: Sequence[tuple[tuple[int, int, int], str]],
                background: tuple[int, int, int] = (0, 0, 0)) -> None:
    """Draw ``entries`` (a swatch of the colour, then the text) in a box in a corner of
    ``image`` (in place), as many as fit in 60% of its height, then how many more there
    are. Nothing is drawn on a picture too small to hold one line."""
    height, width = image.shape[:2]
    face = font(max(10, font_size(width) - 2))
    row = round(face.size * 1.3) if hasattr(face, "size") else 14
    rows = min(len(entries), (int(height * 0.6) - 2 * PAD) // row)
    box_w = min(int(width * 0.6), 2 * PAD + row + 3 + max(
        (int(face.getlength(text)) for _, text in entries), default=0))
    if rows < 1 or box_w < 3 * row:
        return
    shown = list(entries[:rows])
    if len(entries) > rows:  # the last row says what is left out
        shown[-1] = (background, f"… and {len(entries) - rows + 1} more")
    box_h = 2 * PAD + rows * row
    drawn = (image != np.asarray(background, dtype=np.uint8)).any(axis=-1)
    left, top = _corner(drawn, box_w, box_h)
    region = image[top:top + box_h, left:left + box_w]
    region[...] = (region.astype(np.uint16) * 3 // 10).astype(np.uint8)  # darkened 70%
    picture = Image.fromarray(np.ascontiguousarray(region))
    pen = ImageDraw.Draw(picture)
    for k, (rgb, text) in enumerate(shown):
        y = PAD + k * row
        swatch = row - 4
        pen.rectangle([PAD, y + 2, PAD + swatch, y + 2 + swatch], fill=tuple(rgb),
                      outline=TEXT)
        pen.text((PAD + row + 2, y), fitted(text, face, box_w - 2 * PAD - row - 2),
                 fill=TEXT, font=face)
    region[...] = np.asarray(picture)
