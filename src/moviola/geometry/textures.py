"""Texture images as the renderers sample them, and what colours a mesh's faces.

Input: the bytes of an image file and the limit on its pixels; the materials and texture
coordinates of a mesh (an OBJ's ``usemtl`` and ``vt``, or a ``texture`` quad's corners).
Knows: which decoders may read a texture (PNG, JPEG, PPM/PGM/PBM, GIF, BMP, TGA, WebP; the
file's contents decide, not its name, and no other Pillow plugin runs); that an image's size
is in its header, so one over the limit is refused before its pixels are decoded; that an
animated image gives its first frame and texels are RGB bytes (alpha dropped, 16-bit grey
scaled down); the mip pyramid: level 0 is the image, each next level half the size of the one
before (rounded up, so down to 1 x 1), each of its texels the rounded mean of 2 x 2 texels
above (at an odd edge, of those there are).
The sampling itself (bilinear within a level, trilinear between two, repeat wrap, v = 0 the
image's bottom row) is the kernels' (``render/_kernels/texels.pxd``).
Output: ``Texture`` (its digest and its pyramid as arrays), ``Skin`` and ``Paint``;
``TextureError`` with a one-line message naming the file.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from moviola.errors import MoviolaError
from moviola.record import IdentityRecord, record

# Pillow's names of the decoders a texture may use (what ``settings.TEXTURE_FORMATS`` name).
DECODERS = ("PNG", "JPEG", "PPM", "GIF", "BMP", "TGA", "WEBP")


class TextureError(MoviolaError):
    """An image that cannot be used as a texture; the message is one line and names it."""


@record
class Texture(IdentityRecord):
    """An image's mip pyramid: ``texels (N,) uint8`` holds every level's RGB rows, top row
    first, level after level; ``levels (L, 3) int64`` each level's offset into ``texels``,
    width and height (level 0 the image, the last 1 x 1). ``digest``: the SHA-256 of the
    file's bytes. The arrays are read-only."""

    digest: str
    texels: np.ndarray
    levels: np.ndarray

    @property
    def width(self) -> int:
        return int(self.levels[0, 1])

    @property
    def height(self) -> int:
        return int(self.levels[0, 2])

    def level(self, k: int) -> np.ndarray:
        """Level ``k`` as ``(h, w, 3) uint8``, row 0 the top row (a read-only view)."""
        offset, width, height = (int(v) for v in self.levels[k])
        return self.texels[offset:offset + width * height * 3].reshape(height, width, 3)


@record
class Paint(IdentityRecord):
    """One material of a mesh: ``color`` its diffuse colour (r, g, b, 0-1; ka = kd = it) or,
    with a ``texture``, the texel's colour there. ``name`` as the file calls it."""

    name: str
    color: tuple[float, float, float]
    texture: Texture | None = None


@record
class Skin(IdentityRecord):
    """How a mesh's faces are coloured when they are not all one material:
    ``face_group (F,) int32`` indexes ``groups`` (-1: the mesh's own material);
    ``uv (F, 3, 2) float64`` the texture coordinates of each face's three corners (u to the
    right, v up; 0 to 1 across the image, repeated beyond)."""

    face_group: np.ndarray
    groups: tuple[Paint, ...]
    uv: np.ndarray


def pyramid(image: np.ndarray, digest: str) -> Texture:
    """The ``Texture`` of ``image (h, w, 3) uint8`` (row 0 the top row): each level Pillow's
    ``reduce(2)`` of the one before (a texel the rounded mean of a 2 x 2 block, at an odd edge
    of the texels the block holds), in C."""
    from PIL import Image

    levels = [np.ascontiguousarray(image, dtype=np.uint8)]
    picture = Image.fromarray(levels[0], "RGB")
    while picture.size != (1, 1):
        picture = picture.reduce(2)
        levels.append(np.asarray(picture, dtype=np.uint8))
    table = np.zeros((len(levels), 3), dtype=np.int64)
    offset = 0
    for k, level in enumerate(levels):
        table[k] = (offset, level.shape[1], level.shape[0])
        offset += level.size
    texels = np.concatenate([level.ravel() for level in levels])
    texels.flags.writeable = False
    table.flags.writeable = False
    return Texture(digest, texels, table)


def decode(path: Path | str, data: bytes, max_pixels: int) -> np.ndarray:
    """The first frame of the image ``data`` (the bytes of ``path``) as ``(h, w, 3) uint8``,
    row 0 the top row; ``TextureError`` if it is no image of those formats, is damaged, or
    has more than ``max_pixels`` pixels (said before its pixels are decoded)."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(io.BytesIO(data), formats=DECODERS) as im:
            width, height = im.size
            if width * height > max_pixels:
                raise TextureError(f"{path}: the image is {width}x{height}, more than the "
                                   f"limit of {max_pixels} pixels (raise it with --max-pixels)")
            return _rgb(im)
    except TextureError:
        raise
    except UnidentifiedImageError:
        raise TextureError(f"{path}: not an image Moviola reads (PNG, JPEG, PPM, GIF, BMP, TGA "
                           "or WebP)") from None
    except Image.DecompressionBombError:
        raise TextureError(f"{path}: the image is larger than the limit of {max_pixels} "
                           "pixels (raise it with --max-pixels)") from None
    except Exception as exc:  # Pillow raises OSError, ValueError, SyntaxError… on bad data
        detail = " ".join(str(exc).split())[:120] or type(exc).__name__
        raise TextureError(f"{path}: damaged or unreadable image ({detail})") from None


def _rgb(im: object) -> np.ndarray:
    """The frame Pillow has open as RGB bytes (16-bit grey scaled, not clipped)."""
    from PIL import Image

    assert isinstance(im, Image.Image)
    if im.mode == "I" or im.mode.startswith("I;16"):
        grey = np.asarray(im).astype(np.int64)
        grey = (np.clip(grey, 0, 65535) * 255 + 32767) // 65535
        return np.repeat(grey.astype(np.uint8)[:, :, None], 3, axis=2)
    return np.ascontiguousarray(np.asarray(im.convert("RGB"), dtype=np.uint8))


def load(path: Path | str, data: bytes, digest: str, max_pixels: int) -> Texture:
    """The ``Texture`` of the image file ``path`` whose bytes are ``data``."""
    return pyramid(decode(path, data, max_pixels), digest)


def quad_skin(texture: Texture) -> Skin:
    """The skin of a ``texture`` quad drawn as the faces (0, 1, 2) and (0, 2, 3) of its
    corners: the image's bottom-left at corner 0, bottom-right at 1, top-right at 2,
    top-left at 3."""
    uv = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
                   [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
    return Skin(np.zeros(2, dtype=np.int32), (Paint("texture", (1.0, 1.0, 1.0), texture),), uv)


QUAD_FACES = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)
