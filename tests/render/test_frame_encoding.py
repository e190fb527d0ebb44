"""The per-frame encoders the renderer's pipeline uses: the direct PNG writer and GIF blocks.

PNG must decode (with Pillow) to exactly the frame; GIF blocks encoded one frame at a time
(as worker threads do) must join into the same file ``encode_animation`` writes, whose frames
decode to the frames quantized with the one shared palette.
"""

from __future__ import annotations

import io

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from moviola.output import images


@settings(max_examples=40, deadline=None)
@given(arrays(np.uint8, st.tuples(st.integers(1, 40), st.integers(1, 40), st.just(3))))
def test_png_decodes_to_the_frame(frame: np.ndarray) -> None:
    data = images.encode_still(frame, ".png")
    with Image.open(io.BytesIO(data)) as im:
        assert im.format == "PNG" and im.mode == "RGB"
        np.testing.assert_array_equal(np.asarray(im), frame)


def test_png_of_a_view_is_the_view() -> None:
    frame = np.arange(6 * 8 * 3, dtype=np.uint8).reshape(6, 8, 3)
    view = frame[::2, 1::3]
    with Image.open(io.BytesIO(images.encode_png(view))) as im:
        np.testing.assert_array_equal(np.asarray(im), view)


def _frames() -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    base = rng.integers(0, 256, (5, 3), dtype=np.uint8)  # few colours, like flat shading
    return [base[rng.integers(0, 5, (9, 11))] for _ in range(6)]


def test_gif_blocks_join_into_the_animation_file() -> None:
    frames = _frames()
    palette = images.shared_palette([frames[i] for i in images.palette_indices(len(frames))])
    blocks = [images.gif_frame(f, palette, 50) for f in frames]
    joined = images.gif_file(blocks, palette, 11, 9)
    assert joined == images.encode_animation(frames, "gif", 50)
    with Image.open(io.BytesIO(joined)) as im:
        assert getattr(im, "n_frames", 1) == 6
        assert (im.size, im.info["loop"], im.info["duration"]) == ((11, 9), 0, 20)
        for i, frame in enumerate(frames):
            im.seek(i)
            np.testing.assert_array_equal(np.asarray(im.convert("RGB")), frame)


def test_palette_samples_spread_over_the_animation() -> None:
    assert list(images.palette_indices(5)) == [0, 1, 2, 3, 4]
    picked = list(images.palette_indices(100))
    assert picked[0] == 0 and picked[-1] >= 90 and 16 <= len(picked) <= 17


def test_gif_frames_encode_only_what_changed_and_still_decode_exactly() -> None:
    still = np.zeros((30, 40, 3), np.uint8)
    moved = still.copy()
    moved[5:9, 30:33] = (200, 10, 10)  # a small change far from the origin
    frames = [still, moved, moved.copy(), still]  # frame 2 repeats frame 1
    data = images.encode_animation(frames, "gif", 50)
    palette = images.shared_palette(frames)
    assert len(images.gif_frame(moved, palette, 50, still)) < len(
        images.gif_frame(moved, palette, 50)) / 2
    with Image.open(io.BytesIO(data)) as im:
        assert getattr(im, "n_frames", 1) == 4
        for i, frame in enumerate(frames):
            im.seek(i)
            assert im.info["duration"] == 20
            np.testing.assert_array_equal(np.asarray(im.convert("RGB")), frame)


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 90), st.integers(1, 90), st.integers(1, 256), st.integers(0, 2**32 - 1))
def test_gif_lzw_round_trips_any_indices(h: int, w: int, colours: int, seed: int) -> None:
    """The decoded palette indices are the quantized ones. Noise over up to 256 colours makes
    the code width grow to 12 bits and the table fill (a clear code mid-frame); few colours
    make long runs."""
    rng = np.random.default_rng(seed)
    table = rng.integers(0, 256, (256, 3), dtype=np.uint8)
    frame = table[rng.integers(0, colours, (h, w))]
    pal = Image.new("P", (1, 1))
    pal.putpalette(table.tobytes())
    expected = np.asarray(Image.fromarray(frame, "RGB").quantize(palette=pal,
                                                                dither=Image.Dither.NONE))
    data = images.gif_file([images.gif_frame(frame, table.tobytes(), 50)], table.tobytes(), w, h)
    with Image.open(io.BytesIO(data)) as im:
        np.testing.assert_array_equal(np.asarray(im), expected)


@settings(max_examples=20, deadline=None)
@given(st.integers(1, 256), st.integers(0, 2**32 - 1))
def test_a_quantizer_kept_for_the_run_maps_as_a_fresh_palette_does(colours: int,
                                                                    seed: int) -> None:
    """Frames quantized one after another on two threads with the animation's ``Quantizer``
    (Pillow's colour map filled by the frames before) get the indices a palette made for each
    frame alone gives: random colours anywhere in the cube, and a palette of ``colours``
    entries (shorter ones included)."""
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(seed)
    palette = rng.integers(0, 256, (colours, 3), dtype=np.uint8).tobytes()
    frames = [rng.integers(0, 256, (17, 23, 3), dtype=np.uint8) for _ in range(8)]

    def fresh(frame: np.ndarray) -> np.ndarray:
        pal = Image.new("P", (1, 1))
        pal.putpalette(palette)
        return np.asarray(Image.fromarray(frame, "RGB").quantize(palette=pal,
                                                                 dither=Image.Dither.NONE))

    quantizer = images.Quantizer(palette)
    with ThreadPoolExecutor(2) as pool:
        kept = list(pool.map(quantizer.indices, frames + frames))
    for frame, indices in zip(frames + frames, kept, strict=True):
        np.testing.assert_array_equal(indices, fresh(frame))
