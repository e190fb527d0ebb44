"""Image files: PPM (P3/P6), PNG and the other still formats, animations.

Input: images as ``(H, W, 3) uint8`` arrays, row 0 the top row; paths.
Knows: the file formats (encoders give bytes); every write goes through ``moviola.output.files``, so
an interrupted or failed save never leaves a truncated file behind.
Output: bytes, and files on disk.
"""

from __future__ import annotations

import io
import math
import zlib
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from isal import isal_zlib

from moviola.errors import MissingExtra
from moviola.output.files import atomic_path, write_atomic
from moviola.settings import DEFAULT_STILL_SUFFIX, STILL_FORMATS

_PILLOW_NAMES = {
    ".png": "PNG", ".gif": "GIF", ".jpg": "JPEG", ".jpeg": "JPEG",
    ".bmp": "BMP", ".tga": "TGA", ".webp": "WEBP",
}


def _check_image(image: np.ndarray) -> np.ndarray:
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"expected an (H, W, 3) uint8 image, got {image.shape} {image.dtype}")
    return np.ascontiguousarray(image)


def encode_ppm(image: np.ndarray, binary: bool = False) -> bytes:
    """PPM bytes: plain P3 (as in the course notes, one image row per line) or binary P6."""
    image = _check_image(image)
    h, w, _ = image.shape
    if binary:
        return f"P6\n{w} {h}\n255\n".encode() + image.tobytes()
    rows = (" ".join(map(str, row.ravel().tolist())) for row in image)
    return (f"P3\n{w} {h}\n255\n" + "\n".join(rows) + "\n").encode()


def _png_chunk(tag: bytes, data: bytes) -> bytes:
    return (len(data).to_bytes(4, "big") + tag + data
            + zlib.crc32(data, zlib.crc32(tag)).to_bytes(4, "big"))


def encode_png(image: np.ndarray, transparent: Sequence[int] | None = None) -> bytes:
    """PNG bytes: 8-bit RGB, no row filter, deflated by ISA-L at its level 1; with
    ``transparent`` (an RGB colour), a ``tRNS`` chunk makes every pixel of that colour alpha 0
    (PNG's own colour key: the pixels are unchanged, a reader that ignores it shows the colour).

    Written here rather than by Pillow because it is the per-frame cost of an animation:
    Pillow tries every row filter; unfiltered rows are as small for rendered images (large
    flat areas) and encode twice as fast. ISA-L's deflate (a standard zlib stream) is the
    benchmarks README's "PNG compression (ISA-L)" device. Lossless either way.
    """
    image = _check_image(image)
    h, w, _ = image.shape
    rows = np.empty((h, 3 * w + 1), dtype=np.uint8)
    rows[:, 0] = 0  # filter type None
    rows[:, 1:] = image.reshape(h, 3 * w)
    header = w.to_bytes(4, "big") + h.to_bytes(4, "big") + bytes([8, 2, 0, 0, 0])
    trns = b"" if transparent is None else _png_chunk(
        b"tRNS", b"".join(int(c).to_bytes(2, "big") for c in transparent))
    return (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", header) + trns
            + _png_chunk(b"IDAT", isal_zlib.compress(rows.data, 1)) + _png_chunk(b"IEND", b""))


def encode_still(image: np.ndarray, suffix: str, transparent: Sequence[int] | None = None
                 ) -> bytes:
    """The bytes of ``image`` in the format named by ``suffix`` (``.png``, ``.ppm``, …);
    ``transparent``: pixels of that colour get alpha 0 in PNG and WebP (other formats have
    no alpha: ``flags`` warns)."""
    image = _check_image(image)
    suffix = suffix.lower()
    if suffix == ".ppm":
        return encode_ppm(image)
    if suffix == ".png":
        return encode_png(image, transparent)

    if suffix not in _PILLOW_NAMES:
        raise ValueError(f"unsupported image format {suffix!r}; use one of {STILL_FORMATS}")
    buf = io.BytesIO()
    pil = _pil(image, transparent if suffix == ".webp" else None)
    options: dict[str, object] = {}
    if suffix in (".jpg", ".jpeg"):
        options["quality"] = 92
    elif suffix == ".webp":
        options["lossless"] = True
    pil.save(buf, _PILLOW_NAMES[suffix], **options)
    return buf.getvalue()


def _pil(image: np.ndarray, transparent: Sequence[int] | None) -> Any:
    """A Pillow image: RGB, or RGBA with alpha 0 where the pixel is ``transparent``."""
    from PIL import Image

    image = _check_image(image)
    if transparent is None:
        return Image.fromarray(image, "RGB")
    alpha = np.where((image == np.asarray(transparent, np.uint8)).all(axis=2), 0, 255)
    return Image.fromarray(np.dstack([image, alpha.astype(np.uint8)]), "RGBA")


def write_image(image: np.ndarray, path: str | Path, root: Path | None = None) -> Path:
    """Write a still atomically (confined to ``root`` if given: ``files.write_atomic``); the
    format follows the extension (``.png`` if there is none)."""
    path = Path(path)
    if not path.suffix:
        path = path.with_suffix(DEFAULT_STILL_SUFFIX)
    return write_atomic(path, encode_still(image, path.suffix), root=root)


_PALETTE_SAMPLE_PIXELS = 1 << 18


def palette_indices(frames: int) -> range:
    """The frames the shared GIF palette is built from: about 16, spread over the animation,
    and from 8 frames on at most every other one, so that workers have frames left to render
    while the palette is computed."""
    return range(0, frames, max(1 if frames < 8 else 2, frames // 16))


def shared_palette(frames: Sequence[np.ndarray], colors: int = 256) -> bytes:
    """One palette for a whole animation (so colours do not flicker between frames): median
    cut over ``frames`` (the ones ``palette_indices`` picks), as ``RGBRGB…`` bytes.

    Every pixel of small frames; of larger ones every n-th pixel of every n-th row, so that
    about 260,000 are sampled: the median cut's time grows with them (17 frames of 500x500:
    58 ms at n = 2, 19 ms at n = 4) while the palette's mean error over the animation stayed
    within 0.01 of 255 (measured on the torus benchmark and examples/07_animation.mdl).
    """
    step = palette_step(len(frames), frames[0].shape[1], frames[0].shape[0])
    return palette_of([f[::step, ::step] for f in frames], colors)


def palette_step(frames: int, width: int, height: int) -> int:
    """Every n-th pixel of every n-th row goes into the palette (see ``shared_palette``)."""
    return max(1, round(math.sqrt(frames * width * height / _PALETTE_SAMPLE_PIXELS)))


def palette_of(sample: Sequence[np.ndarray], colors: int = 256) -> bytes:
    """The median-cut palette of frames already cut down by ``palette_step``."""
    from PIL import Image

    mosaic = Image.fromarray(np.ascontiguousarray(np.concatenate(sample, axis=0)), "RGB")
    quantized = mosaic.quantize(colors=colors, method=Image.Quantize.MEDIANCUT,
                                dither=Image.Dither.NONE)
    return bytes(quantized.getpalette() or [0, 0, 0])


def gif_delay_cs(fps: float) -> int:
    """GIF delays are in hundredths of a second: the frame time rounded to one, at least 1."""
    duration_ms = 1000.0 / fps
    return max(10, round(duration_ms / 10) * 10) // 10


def palette_entries(region: np.ndarray, palette: bytes) -> np.ndarray:
    """``(H, W) uint8``: the entry of ``palette`` of each pixel of ``region`` ``(H, W, 3)``,
    exactly as Pillow's ``quantize`` (no dither) maps them (``gif_indices_kernel``)."""
    from moviola.render import _kernels

    cells = np.full(_kernels.GIF_CELLS, -1, dtype=np.int16)
    return _kernels.gif_indices_kernel(region, palette, cells).reshape(region.shape[:2])


def gif_frame(image: np.ndarray, palette: bytes, fps: float,
              previous: np.ndarray | None = None) -> bytes:
    """One frame of a GIF that uses ``palette`` as its global colour table: the graphic
    control block (delay; disposal 1, "leave in place"), image descriptor (no local colour
    table) and LZW data in sub-blocks.

    With the ``previous`` frame, only the rectangle where the two differ is encoded (the
    rest stays on screen from before): smaller files, and less to quantize and compress.
    Frames depend on nothing else, so threads can encode them in any order and
    ``gif_file`` only joins them.
    """
    from moviola.render import _kernels

    image = _check_image(image)
    top, left, bottom, right = 0, 0, image.shape[0], image.shape[1]
    if previous is not None and previous.shape == image.shape:
        box = _kernels.gif_changed_box(image, _check_image(previous))
        # Nothing changed: one pixel, so that the frame keeps its delay.
        top, left, bottom, right = (0, 0, 1, 1) if box is None else box
    indices = palette_entries(image[top:bottom, left:right], palette)
    blocks = _kernels.gif_lzw_kernel(indices.ravel()).tobytes()
    control = b"!\xf9\x04\x04" + gif_delay_cs(fps).to_bytes(2, "little") + b"\x00\x00"
    descriptor = b"," + b"".join(int(v).to_bytes(2, "little") for v in
                                 (left, top, right - left, bottom - top)) + b"\x00"
    return control + descriptor + b"\x08" + blocks


def gif_file(frames: Sequence[bytes], palette: bytes, width: int, height: int) -> bytes:
    """A looping GIF89a: header, ``palette`` as the global colour table, ``frames`` (from
    ``gif_frame``) and the trailer."""
    return gif_header(palette, width, height) + b"".join(frames) + GIF_TRAILER


GIF_TRAILER = b";"


def gif_header(palette: bytes, width: int, height: int) -> bytes:
    """A looping GIF89a's bytes before its first frame: ``palette`` as the global table."""
    entries = max(2, len(palette) // 3)
    bits = max(1, (entries - 1).bit_length())  # the table holds 2**bits colours
    table = palette[: 3 * entries].ljust(3 * (1 << bits), b"\0")
    return (b"GIF89a" + width.to_bytes(2, "little") + height.to_bytes(2, "little")
            + bytes([0x80 | (bits - 1), 0, 0]) + table
            + b"!\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")  # loop forever


def encode_animation(frames: Sequence[np.ndarray], fmt: str, fps: float,
                     transparent: Sequence[int] | None = None) -> bytes:
    """GIF (one shared palette), APNG or WebP bytes of ``frames``, looping forever; APNG and
    WebP with alpha 0 where a pixel is ``transparent`` (if given)."""
    if not frames:
        raise ValueError("an animation needs at least one frame")
    duration_ms = 1000.0 / fps
    buf = io.BytesIO()
    if fmt == "gif":
        palette = shared_palette([frames[i] for i in palette_indices(len(frames))])
        h, w, _ = _check_image(frames[0]).shape
        blocks = [gif_frame(f, palette, fps, frames[i - 1] if i else None)
                  for i, f in enumerate(frames)]
        return gif_file(blocks, palette, w, h)
    if fmt in ("apng", "webp"):
        pils = [_pil(f, transparent) for f in frames]
        name = "PNG" if fmt == "apng" else "WEBP"
        extra: dict[str, object] = {"compress_level": 1} if fmt == "apng" else {"lossless": True}
        pils[0].save(buf, name, save_all=True, append_images=pils[1:],
                     duration=round(duration_ms), loop=0, **extra)
    else:
        raise ValueError(f"unsupported animation format {fmt!r}")
    return buf.getvalue()


def write_animation(frames: Sequence[np.ndarray], path: str | Path, fmt: str, fps: float,
                    root: Path | None = None, transparent: Sequence[int] | None = None
                    ) -> Path:
    path = Path(path)
    if fmt == "mp4":
        return write_mp4(frames, path, fps, root)
    return write_atomic(path, encode_animation(frames, fmt, fps, transparent), root=root)


def write_mp4(frames: Iterable[np.ndarray], path: Path, fps: float, root: Path | None = None
              ) -> Path:
    """MP4 (H.264) through imageio-ffmpeg, padded to even sizes; needs the ``mp4`` extra.
    ``frames`` may be a generator: each is sent to ffmpeg as it comes."""
    try:
        import imageio_ffmpeg
    except ImportError as exc:
        raise MissingExtra("MP4 output", "mp4", "imageio-ffmpeg") from exc
    with atomic_path(path, suffix=".mp4", root=root) as tmp:  # ffmpeg picks the format by it
        writer = None
        try:
            for frame in frames:
                h, w, _ = frame.shape
                pad_h, pad_w = h % 2, w % 2
                if writer is None:
                    writer = imageio_ffmpeg.write_frames(
                        str(tmp), (w + pad_w, h + pad_h), fps=fps, codec="libx264",
                        pix_fmt_out="yuv420p", macro_block_size=1, ffmpeg_log_level="error")
                    writer.send(None)
                padded = np.pad(frame, ((0, pad_h), (0, pad_w), (0, 0)))
                writer.send(np.ascontiguousarray(padded))
        finally:
            if writer is not None:
                writer.close()
        if writer is None:
            raise ValueError("an animation needs at least one frame")
    return path
