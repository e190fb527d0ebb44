"""A reel gives back the frames it was given, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from moviola.teach.reels import Reel


@given(st.lists(arrays(np.uint8, (4, 5, 3)), min_size=1, max_size=6))
def test_a_reel_gives_back_its_frames(frames: list[np.ndarray]) -> None:
    reel = Reel()
    for frame in frames:
        reel.add(frame)
    assert len(reel) == len(frames)
    assert all(np.array_equal(a, b) for a, b in zip(reel, frames, strict=True))
    assert np.array_equal(reel[-1], frames[-1]) and len(reel[1:]) == len(frames) - 1


def test_a_reels_frames_have_one_size() -> None:
    reel = Reel()
    reel.add(np.zeros((4, 5, 3), np.uint8))
    with pytest.raises(ValueError, match="one size"):
        reel.add(np.zeros((5, 4, 3), np.uint8))
