"""A reel: an animation's frames held deflated, for the encoders that need them all at once.

Input: frames ``(H, W, 3) uint8`` of one size, as they are made.
Knows: that a GIF's shared palette needs frames from all over the animation before the
first is encoded, and Pillow's APNG and WebP writers take every frame at once; that a
rendered frame deflates well (zlib's fastest level: a few milliseconds each, a tenth of the
size or less), so a reel holds tens of frames in the memory of one.
Output: the frames again, as a sequence (each inflated when asked for), for
``output.images.encode_animation`` and ``write_animation``.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from typing import overload

import numpy as np


class Reel(Sequence[np.ndarray]):
    def __init__(self) -> None:
        self._frames: list[bytes] = []
        self._shape: tuple[int, ...] = ()

    def add(self, image: np.ndarray) -> None:
        if self._frames and image.shape != self._shape:
            raise ValueError(f"a reel's frames have one size: {image.shape} after "
                             f"{self._shape}")
        self._shape = image.shape
        self._frames.append(zlib.compress(np.ascontiguousarray(image).tobytes(), 1))

    def __len__(self) -> int:
        return len(self._frames)

    @overload
    def __getitem__(self, i: int) -> np.ndarray: ...
    @overload
    def __getitem__(self, i: slice) -> list[np.ndarray]: ...

    def __getitem__(self, i: int | slice) -> np.ndarray | list[np.ndarray]:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        data = zlib.decompress(self._frames[i])
        return np.frombuffer(data, dtype=np.uint8).reshape(self._shape)
