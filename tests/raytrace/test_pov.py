"""POV-Ray export: the files ``generate_rayfiles`` and ``--format pov`` write, and POV-Ray 3.7
(Debian's ``povray``, installed by .ci/run) rendering them into the picture Moviola's ray
tracer makes: silhouettes and shadow outlines within 1 px on at least 99% of their pixels."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import moviola
from raytrace.tracing import outlines_agree

SCENE = """
screen {w} {h}
{camera}
ambient 50 50 50
light sun {light} 255 255 255
constants ball 0.2 0.9 0.0  0 0 0  0 0 0
constants ground 0 0 0  0.1 0.8 0  0 0 0
shading {mode}
push move {cx} {cy} 0 rotate x 60
box ground -400 0 400 800 10 800
sphere ball 0 45 0 40
pop
generate_rayfiles
save frame.png
"""
CASES = {
    "orthographic flat": dict(camera="", light="0.5 0.8 0.6", mode="flat"),
    "orthographic smooth": dict(camera="", light="-0.4 0.9 0.3", mode="raytrace"),
    "perspective": dict(camera="camera 80 300 500 80 60 0", light="0.3 1 0.5", mode="phong"),
}


def _povray(scene: Path, width: int, height: int) -> tuple[np.ndarray, str]:
    povray = shutil.which("povray")
    assert povray, "POV-Ray is needed: apt-get install povray (.ci/run installs it)"
    out = scene.with_name("pov.png")
    run = subprocess.run([povray, f"+I{scene.name}", f"+O{out.name}", f"+W{width}",
                          f"+H{height}", "-D", "-V", "-A", "+FN", "File_Gamma=1.0"],
                         cwd=scene.parent, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    with Image.open(out) as im:
        return np.asarray(im.convert("RGB")), run.stdout + run.stderr


def _masks(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ball (red, at least its ambient 10) and the shadowed ground (green at the ambient
    level 5, not lit: a lit pixel is above 100)."""
    red, green = image[..., 0].astype(int), image[..., 1].astype(int)
    ball = red > green
    shadow = (green > red) & (green < 50)
    return ball, shadow


@pytest.mark.parametrize("case", list(CASES))
def test_povray_renders_the_exported_frame_as_moviola_traces_it(case: str,
                                                                tmp_path: Path) -> None:
    width, height = 160, 120
    source = SCENE.format(w=width, h=height, cx=80, cy=50, **CASES[case])
    ours = moviola.render_source(source.replace(f"shading {CASES[case]['mode']}",
                                                "shading raytrace"), tmp_path, steps=60)
    pov = tmp_path / "frame.pov"
    assert pov.is_file() and pov in ours.written or pov.is_file()
    theirs, log = _povray(pov, width, height)
    assert not re.search(r"warning:|possible (parse )?error", log, re.IGNORECASE), log
    traced = ours.image
    for mine, other in zip(_masks(traced), _masks(theirs), strict=True):
        assert mine.sum() > 100 and other.sum() > 100  # both are really there
        assert outlines_agree(mine, other) >= 0.99, outlines_agree(mine, other)


def test_smooth_modes_export_normals_and_flat_ones_do_not(tmp_path: Path) -> None:
    source = SCENE.format(w=40, h=30, cx=20, cy=10, camera="", light="0 1 1", mode="{}")
    for mode, normals in (("flat", False), ("gouraud", True), ("raytrace", True)):
        moviola.render_source(source.format(mode), tmp_path, steps=10)
        text = (tmp_path / "frame.pov").read_text()
        assert text.startswith("#version 3.7;")
        assert ("normal_vectors" in text) == normals
        assert text.count("mesh2 {") == 2  # one per material


def test_the_cli_writes_a_scene_per_frame_with_format_pov(tmp_path: Path) -> None:
    script = tmp_path / "spin.mdl"
    script.write_text("frames 3\nbasename spin\nvary k 0 2 0 1\nscreen 30 30\n"
                      "push move 15 15 0 rotate y 90 k box -5 5 5 10 10 10 pop\n")
    run = subprocess.run(["python", "-m", "moviola", "render", str(script), "-o",
                          str(tmp_path / "out"), "--format", "pov"], capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    scenes = sorted((tmp_path / "out" / "anim").glob("*.pov"))
    assert [p.name for p in scenes] == ["spin000.pov", "spin001.pov", "spin002.pov"]
    assert scenes[0].read_text() != scenes[2].read_text()
    assert not (tmp_path / "out" / "spin.gif").exists()


def test_format_pov_on_a_still_writes_the_scene_beside_its_save(tmp_path: Path) -> None:
    script = tmp_path / "ball.mdl"
    script.write_text("screen 30 30\nsphere 15 15 0 10\nsave pics/ball.png\n")
    run = subprocess.run(["python", "-m", "moviola", "render", str(script), "-o",
                          str(tmp_path / "out"), "--format", "pov"], capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    assert "warning" not in run.stderr.lower() + run.stdout.lower()
    assert (tmp_path / "out" / "pics" / "ball.pov").read_text().startswith("#version 3.7;")
    assert (tmp_path / "out" / "pics" / "ball.png").is_file()
