"""PPM P3/P6 round trips, the notes' sample file, atomic writes, stills and animations."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

import ppm
from moviola.output import files, images

small_images = st.tuples(st.integers(1, 9), st.integers(1, 9)).flatmap(
    lambda hw: arrays(np.uint8, (hw[0], hw[1], 3)))


@given(small_images, st.booleans())
def test_ppm_round_trip(image: np.ndarray, binary: bool) -> None:
    assert np.array_equal(ppm.decode_ppm(images.encode_ppm(image, binary)), image)


def test_notes_yellow_sample_reads() -> None:
    row = "255 255 0 " * 5
    text = "P3\n5 5\n255\n" + "\n".join([row] * 5) + "\n"
    image = ppm.decode_ppm(text.encode())
    assert image.shape == (5, 5, 3)
    assert (image == [255, 255, 0]).all()


def test_p3_with_odd_whitespace_and_comments() -> None:
    text = b"P3 # magic\n# a comment line\n 2\t1 # size\n255\n1 2 3\t\t4\n5 # mid\n   6\n"
    image = ppm.decode_ppm(text)
    assert image.tolist() == [[[1, 2, 3], [4, 5, 6]]]


def test_p3_plain_output_is_course_format() -> None:
    image = np.array([[[255, 0, 0], [0, 255, 0]]], dtype=np.uint8)
    assert images.encode_ppm(image) == b"P3\n2 1\n255\n255 0 0 0 255 0\n"


def test_p3_rescales_other_maximum() -> None:
    assert ppm.decode_ppm(b"P3 1 1 15 15 0 7").tolist() == [[[255, 0, 119]]]


@pytest.mark.parametrize("data", [b"P3 2 2 255 1 2 3", b"P5 1 1 255 0", b"P6 2 2 255 ab",
                                  b"P3 x 1 255 0 0 0", b"", b"P3 0 0 255"])
def test_bad_ppm_is_rejected(data: bytes) -> None:
    with pytest.raises(ppm.ImageFormatError):
        ppm.decode_ppm(data)


@pytest.mark.parametrize("suffix", [".png", ".bmp", ".tga", ".webp", ".ppm"])
def test_lossless_stills_round_trip(tmp_path: Path, suffix: str) -> None:
    image = np.random.default_rng(1).integers(0, 256, (6, 4, 3), dtype=np.uint8)
    path = images.write_image(image, tmp_path / f"pic{suffix}")
    if suffix == ".ppm":
        back = ppm.read_ppm(path)
    else:
        with Image.open(path) as im:
            back = np.asarray(im.convert("RGB"))
    assert np.array_equal(back, image)


def test_no_extension_gets_png(tmp_path: Path) -> None:
    path = images.write_image(np.zeros((2, 2, 3), np.uint8), tmp_path / "sub" / "pic")
    assert path == tmp_path / "sub" / "pic.png"
    assert path.read_bytes().startswith(b"\x89PNG")


def test_failed_write_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "out.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError), files.atomic_open(target) as fh:
        fh.write(b"half")
        raise RuntimeError("disk full")
    assert target.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [target]


def test_gif_uses_one_palette_and_course_delay(tmp_path: Path) -> None:
    frames = [np.full((8, 8, 3), (i * 30, 255 - i * 30, 7), np.uint8) for i in range(5)]
    path = images.write_animation(frames, tmp_path / "a.gif", "gif", fps=50)
    with Image.open(path) as im:
        assert im.n_frames == 5
        assert im.info["duration"] == 20
        assert im.info["loop"] == 0
        palettes = set()
        for i in range(5):
            im.seek(i)
            palettes.add(bytes(im.getpalette() or []))
            assert np.array_equal(np.asarray(im.convert("RGB"))[0, 0], frames[i][0, 0])
    assert len(palettes - {b""}) == 1  # later frames reuse the global colour table


def test_apng_round_trip(tmp_path: Path) -> None:
    frames = [np.full((4, 4, 3), i * 50, np.uint8) for i in range(3)]
    path = images.write_animation(frames, tmp_path / "a.png", "apng", fps=10)
    with Image.open(path) as im:
        assert im.n_frames == 3
        im.seek(2)
        assert np.array_equal(np.asarray(im.convert("RGB")), frames[2])
