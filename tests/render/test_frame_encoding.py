"""The per-frame encoders the renderer's pipeline uses: the direct PNG writer and GIF blocks.

PNG must decode (with Pillow) to exactly the frame; GIF blocks encoded one frame at a time
(as worker threads do) must join into the same file ``encode_animation`` writes, whose frames
decode to the frames quantized with the one shared palette.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from moviola.output import images
from moviola.render import _kernels
from naive import naive_changed_box, naive_palette_index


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


_frame_pair = st.tuples(st.integers(1, 12), st.integers(1, 12), st.integers(0, 2**32 - 1))


@settings(max_examples=80, deadline=None)
@given(_frame_pair, st.integers(0, 6))
def test_the_changed_box_bounds_every_changed_pixel(shape: tuple[int, int, int],
                                                     changes: int) -> None:
    """Against the twin: a few changed bytes (one channel of a pixel is enough), or none."""
    h, w, seed = shape
    rng = np.random.default_rng(seed)
    previous = rng.integers(0, 3, (h, w, 3), dtype=np.uint8)
    image = previous.copy()
    for _ in range(changes):
        y, x, c = rng.integers(0, h), rng.integers(0, w), rng.integers(0, 3)
        image[y, x, c] = (int(image[y, x, c]) + 1 + rng.integers(0, 254)) % 256
    assert _kernels.gif_changed_box(image, previous) == naive_changed_box(
        image.tolist(), previous.tolist())


def _tie_prone_palette(rng: np.random.Generator, entries: int) -> np.ndarray:
    """Entries on a coarse grid, some repeated: many pixels lie equally near two or more."""
    grid = rng.integers(0, 9, (entries, 3)) * 32
    repeats = rng.integers(0, entries, entries // 3)
    grid[rng.integers(0, entries, repeats.size)] = grid[repeats]
    return np.clip(grid, 0, 255).astype(np.uint8)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 256), st.integers(0, 2**32 - 1), st.booleans())
def test_palette_entries_are_pillows_and_the_twins(entries: int, seed: int,
                                                    ties: bool) -> None:
    """Each pixel's entry (through a strided view, and with the kernel's cells kept from a
    first frame to a second) is the twin's and Pillow's: random palettes, and tie-prone
    ones."""
    rng = np.random.default_rng(seed)
    table = (_tie_prone_palette(rng, entries) if ties
             else rng.integers(0, 256, (entries, 3), dtype=np.uint8))
    pal = Image.new("P", (1, 1))
    pal.putpalette(table.tobytes())
    cells = np.full(_kernels.GIF_CELLS, -1, np.int16)
    for _ in range(2):
        frame = rng.integers(0, 256, (13, 34, 3), dtype=np.uint8)
        view = frame[1::2, ::3]
        pillow = np.asarray(Image.fromarray(np.ascontiguousarray(view), "RGB").quantize(
            palette=pal, dither=Image.Dither.NONE))
        np.testing.assert_array_equal(images.palette_entries(view, table.tobytes()), pillow)
        kept = _kernels.gif_indices_kernel(view, table.tobytes(), cells)
        np.testing.assert_array_equal(kept.reshape(view.shape[:2]), pillow)
        twin = [[naive_palette_index(p, table.tolist()) for p in row] for row in view.tolist()]
        np.testing.assert_array_equal(pillow, np.array(twin, dtype=np.uint8))


def test_the_gif_kernels_refuse_what_they_cannot_index() -> None:
    frame = np.zeros((2, 3, 3), np.uint8)
    cells = np.full(_kernels.GIF_CELLS, -1, np.int16)
    for palette, cells_ in ((b"", cells), (b"\0" * 4, cells), (b"\0" * 771, cells),
                            (b"\0" * 3, cells[:-1])):
        with pytest.raises(ValueError):
            _kernels.gif_indices_kernel(frame, palette, cells_)
    with pytest.raises(ValueError):
        _kernels.gif_indices_kernel(np.zeros((2, 3, 4), np.uint8), b"\0" * 3, cells)
    with pytest.raises(ValueError):
        _kernels.gif_changed_box(frame, np.zeros((2, 4, 3), np.uint8))


def test_every_colour_cell_gets_pillows_entry() -> None:
    """All 64**3 cells' colours at once, for a random palette, a tie-prone one with repeated
    entries, and a single entry: the kernel's search outwards in red order finds Pillow's."""
    rng = np.random.default_rng(3)
    axis = np.arange(0, 256, 4)
    every = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).astype(np.uint8)
    every = every.reshape(512, 512, 3)
    for table in (rng.integers(0, 256, (256, 3), dtype=np.uint8), _tie_prone_palette(rng, 200),
                  rng.integers(0, 256, (1, 3), dtype=np.uint8)):
        pal = Image.new("P", (1, 1))
        pal.putpalette(table.tobytes())
        pillow = np.asarray(Image.fromarray(every, "RGB").quantize(
            palette=pal, dither=Image.Dither.NONE))
        np.testing.assert_array_equal(images.palette_entries(every, table.tobytes()), pillow)
