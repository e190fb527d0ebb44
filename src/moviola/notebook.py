"""How a rendering shows itself in a notebook: compact, whatever the animation's length.

Input: an animation's frames ``(H, W, 3) uint8`` and its frame rate.
Knows: what embeds small: H.264 in MP4 when the ``mp4`` extra is installed (a
``<video>`` that loops), else a lossy animated WebP (an ``<img>``); that a notebook is no
place for thousands of frames (at most ``MAX_FRAMES``, evenly spread, the rate kept).
Output: the HTML of the player, its media inlined as base64.
"""

from __future__ import annotations

import base64
import importlib.util
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from moviola.output import images

MAX_FRAMES = 150  # a notebook player of more frames shows every k-th one
WEBP_QUALITY = 80


def _spread(frames: Sequence[np.ndarray], fps: float) -> tuple[list[np.ndarray], float, str]:
    """At most MAX_FRAMES frames, every k-th, and the rate that keeps the duration."""
    if len(frames) <= MAX_FRAMES:
        return list(frames), fps, ""
    step = -(-len(frames) // MAX_FRAMES)
    note = f"every {step}th of {len(frames)} frames"
    return list(frames[::step]), fps / step, note


def _mp4(frames: list[np.ndarray], fps: float) -> bytes:
    with tempfile.TemporaryDirectory(prefix="moviola-nb-") as folder:
        path = images.write_mp4(frames, Path(folder) / "player.mp4", fps)
        return path.read_bytes()


def _webp(frames: list[np.ndarray], fps: float) -> bytes:
    import io

    from PIL import Image

    pils = [Image.fromarray(f, "RGB") for f in frames]
    buf = io.BytesIO()
    pils[0].save(buf, "WEBP", save_all=True, append_images=pils[1:], loop=0,
                 duration=max(1, round(1000 / fps)), quality=WEBP_QUALITY, method=4)
    return buf.getvalue()


def player(frames: Sequence[np.ndarray], fps: float) -> str:
    """The HTML of a looping player of ``frames`` at ``fps``, small enough for a notebook."""
    shown, rate, note = _spread(frames, fps)
    title = f"Moviola animation: {len(frames)} frames at {fps:g} fps" + (
        f" (showing {note})" if note else "")
    if importlib.util.find_spec("imageio_ffmpeg") is not None:
        data = base64.b64encode(_mp4(shown, rate)).decode()
        return (f'<video autoplay loop muted playsinline controls title="{title}" '
                f'src="data:video/mp4;base64,{data}"></video>')
    data = base64.b64encode(_webp(shown, rate)).decode()
    return f'<img src="data:image/webp;base64,{data}" alt="{title}" title="{title}"/>'
