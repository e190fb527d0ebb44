"""The Python side of a rendering: a one-line repr, save(), show(), and a compact notebook
player (project issue "Experience, round 2", items 2 and 6)."""

from __future__ import annotations

import base64
import io
import json
import os
import re
import stat
from pathlib import Path

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient
from PIL import Image

import moviola
from moviola import notebook

ANIMATION = ("screen 60 40\nframes 5\nbasename spin\nvary k 0 4 0 1\nmove 30 20 0\n"
             "rotate y 100 k\nbox -10 10 10 20 20 20\n")
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_repr_is_one_line_without_pixels() -> None:
    result = moviola.render_source(ANIMATION, steps=8)
    text = repr(result)
    assert "\n" not in text and len(text) < 120
    assert re.fullmatch(r"<Rendering: 5 frames of 60x40, \d+\.\d\d s, 0 warnings, "
                        r"0 files written>", text), text


def test_save_writes_a_still_by_its_extension(tmp_path: Path) -> None:
    still = moviola.render_source("screen 30 20 sphere 15 10 0 8", steps=12)
    assert still.save(tmp_path / "a").name == "a.png"
    with Image.open(tmp_path / "a.png") as im:
        assert np.array_equal(np.asarray(im.convert("RGB")), still.image)
    assert still.save(tmp_path / "a.ppm").read_bytes().startswith(b"P3")


@pytest.mark.parametrize(("name", "frames"), [("a.gif", 5), ("a.png", 5), ("a.webp", 5)])
def test_save_writes_an_animation_by_its_extension(tmp_path: Path, name: str,
                                                   frames: int) -> None:
    result = moviola.render_source(ANIMATION, steps=8)
    with Image.open(result.save(tmp_path / name)) as im:
        assert im.n_frames == frames
        im.seek(3)
        assert np.array_equal(np.asarray(im.convert("RGB")), result.frames[3])


def test_save_refuses_an_animation_as_a_still_format(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="an animation is saved as"):
        moviola.render_source(ANIMATION, steps=8).save(tmp_path / "a.jpg")


def test_show_opens_the_viewer(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                               capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "opened.txt"
    viewer = tmp_path / "bin" / "xdg-open"
    viewer.parent.mkdir()
    viewer.write_text(f'#!/bin/sh\necho "$1" >> {log}\n')
    viewer.chmod(viewer.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{viewer.parent}{os.pathsep}{os.environ['PATH']}")
    monkeypatch.setenv("DISPLAY", ":99")
    path = moviola.render_source("screen 30 20 sphere 15 10 0 8", steps=12).show()
    assert path is not None and path.suffix == ".png"
    assert log.read_text().strip() == str(path)
    assert capsys.readouterr().err == ""
    path.unlink()
    monkeypatch.delenv("DISPLAY")
    path = moviola.render_source(ANIMATION, steps=8).show()
    assert path is not None and path.suffix == ".gif"
    assert "no screen here" in capsys.readouterr().err
    path.unlink()


def test_the_player_is_mp4_with_the_extra_and_webp_without(monkeypatch: pytest.MonkeyPatch
                                                            ) -> None:
    result = moviola.render_source(ANIMATION, steps=8)
    html = result._repr_html_()
    assert html is not None and html.startswith("<video") and "data:video/mp4;base64," in html
    monkeypatch.setattr(notebook.importlib.util, "find_spec", lambda name: None)
    html = result._repr_html_()
    assert html is not None
    match = re.search(r'src="data:image/webp;base64,([A-Za-z0-9+/=]+)"', html)
    assert match, html[:80]
    with Image.open(io.BytesIO(base64.b64decode(match.group(1)))) as im:
        assert im.n_frames == 5 and im.size == (60, 40)


def test_a_long_animation_shows_a_bounded_number_of_frames() -> None:
    frames = [np.full((4, 4, 3), i % 256, dtype=np.uint8) for i in range(1000)]
    shown, fps, note = notebook._spread(frames, 50.0)
    assert len(shown) <= notebook.MAX_FRAMES and note == "every 7th of 1000 frames"
    assert abs(len(shown) / fps - len(frames) / 50.0) < 7 / 50.0  # the duration is kept


def test_a_notebook_with_a_60_frame_animation_stays_small(tmp_path: Path) -> None:
    script = EXAMPLES / "07_animation.mdl"
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(
        f"import moviola\nresult = moviola.render_file({str(script)!r})\nresult"),
        nbformat.v4.new_code_cell("result")]
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    path = tmp_path / "run.ipynb"
    nbformat.write(nb, path)
    outputs = [o for cell in nb.cells for o in cell.outputs]
    assert any("text/html" in o.get("data", {}) for o in outputs), json.dumps(outputs)[:300]
    frames = len(moviola.render_file(script, steps=8).frames)
    assert frames >= 60
    assert path.stat().st_size < 1_000_000, path.stat().st_size  # two players of it
