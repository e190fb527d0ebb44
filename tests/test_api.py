"""The Python API: renders as arrays, files only with an output folder, notebook display."""

from __future__ import annotations

import io
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import moviola
import ppm

ANIMATION = """screen 60 40
frames 5 basename spin
vary k 0 4 0 1
push move 30 20 0 rotate y 90 k move 15 0 0
box -8 8 8 16 16 16
pop
"""


def decode(data: bytes) -> list[np.ndarray]:
    """Every frame of a PNG or APNG."""
    frames = []
    with Image.open(io.BytesIO(data)) as im:
        for i in range(getattr(im, "n_frames", 1)):
            im.seek(i)
            frames.append(np.asarray(im.convert("RGB")))
    return frames


def test_render_source_returns_arrays_and_writes_nothing(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = moviola.render_source("screen 50 30 sphere 25 15 0 10 save a.png display",
                                   steps=12)
    assert result.image.shape == (30, 50, 3) and result.image.dtype == np.uint8
    assert result.image[15, 25].any() and not result.image[0, 0].any()
    assert result.written == [] and list(tmp_path.iterdir()) == []


def test_render_file_writes_into_the_output_folder(tmp_path: Path) -> None:
    script = tmp_path / "s.mdl"
    script.write_text("screen 20 20 box 2 18 0 16 16 16 save pics/b.ppm")
    result = moviola.render_file(script, tmp_path / "out")
    assert result.written == [tmp_path / "out" / "pics" / "b.ppm"]
    assert np.array_equal(ppm.read_ppm(result.written[0]), result.image)


def test_compile_error_carries_every_diagnostic() -> None:
    with pytest.raises(moviola.CompileError) as info:
        moviola.render_source("sphre 1 2 3 4\nbox 1 2\n", filename="bad.mdl")
    messages = [d.message for d in info.value.diagnostics]
    assert len(messages) == 2 and "unknown command 'sphre'" in messages[0]
    assert "bad.mdl:1:1: error" in str(info.value)


def test_still_repr_png_round_trips() -> None:
    result = moviola.render_source("screen 30 20 sphere 15 10 0 8", steps=12)
    data = result._repr_png_()
    assert data is not None and data.startswith(b"\x89PNG\r\n\x1a\n")
    frames = decode(data)
    assert len(frames) == 1 and np.array_equal(frames[0], result.image)
    assert result._repr_html_() is None, "a still shows as PNG, not HTML"


class FakeShell:
    """What ``IPython.get_ipython()`` returns inside Jupyter (only its class name matters)."""


FakeShell.__name__ = "ZMQInteractiveShell"


@pytest.fixture
def notebook(monkeypatch: pytest.MonkeyPatch) -> list[bytes]:
    """A fake IPython kernel; returns the list of PNGs passed to ``display``."""
    shown: list[bytes] = []
    ipython = types.ModuleType("IPython")
    ipython.get_ipython = lambda: FakeShell()  # type: ignore[attr-defined]
    display = types.ModuleType("IPython.display")
    display.Image = lambda data: data  # type: ignore[attr-defined]
    display.display = shown.append  # type: ignore[attr-defined]
    ipython.display = display  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "IPython", ipython)
    monkeypatch.setitem(sys.modules, "IPython.display", display)
    return shown


def test_display_in_a_notebook_shows_inline(notebook: list[bytes], tmp_path: Path) -> None:
    result = moviola.render_source("screen 30 20 box 5 15 0 10 10 10 display "
                                   "sphere 20 10 0 5 display", steps=12)
    assert len(notebook) == 2, "each display shows one picture"
    first, second = (decode(png)[0] for png in notebook)
    assert np.array_equal(second, result.image)
    assert not np.array_equal(first, second), "display shows the image as it is at that line"
    assert result.written == []


def test_display_in_a_notebook_with_an_output_folder_writes_no_display_png(
        notebook: list[bytes], tmp_path: Path) -> None:
    result = moviola.render_source("screen 20 20 box 5 15 0 10 10 10 display", tmp_path)
    assert len(notebook) == 1 and result.written == []
    assert not (tmp_path / "display.png").exists()


def test_display_without_a_notebook_writes_display_png(tmp_path: Path) -> None:
    result = moviola.render_source("screen 20 20 display box 5 15 0 10 10 10 display", tmp_path)
    assert result.written == [tmp_path / "display.png", tmp_path / "display-2.png"]


def test_every_error_moviola_raises_on_purpose_shares_one_base(tmp_path: Path) -> None:
    from moviola.errors import RenderError
    from moviola.geometry.meshes import MeshError
    from moviola.geometry.transforms import StackError
    from moviola.output.files import EscapeError
    from moviola.output.naming import NamingError

    for error in (moviola.CompileError, MeshError, StackError, EscapeError, NamingError,
                  RenderError):
        assert issubclass(error, moviola.MoviolaError), error
    with pytest.raises(moviola.MoviolaError):
        moviola.render_source("sphre 0 0 0 1")
    with pytest.raises(moviola.MoviolaError):
        moviola.render_source("sphere 0 0 0 1", tmp_path / "a#b" / "x.png")


@pytest.mark.parametrize(("options", "error"), [
    ({"frame": -1}, ValueError), ({"frame": 1.5}, ValueError), ({"frame": True}, ValueError),
    ({"limits": 3}, TypeError), ({"frames": [3, 1]}, ValueError)])
def test_bad_arguments_raise_value_or_type_errors(options: dict[str, object],
                                                  error: type[Exception]) -> None:
    with pytest.raises(error):
        moviola.render_source("frames 4 vary k 0 3 0 1 sphere 0 0 0 10", **options)
