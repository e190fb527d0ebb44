"""POV-Ray export: the files ``generate_rayfiles`` and ``--format pov`` write, and POV-Ray 3.7
(Debian's ``povray``, installed by .ci/run) rendering them with no flag at all (``povray
NAME.ini`` in their folder) into the picture Moviola's ray tracer makes: every pixel within 2
of Moviola's on at least 99% of the picture, silhouettes and shadow outlines within 1 px."""

from __future__ import annotations

import os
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
constants chrome 0.1 0.1 0.1  0.1 0.1 0.1  0.4 0.4 0.4
finish chrome reflect 0.7 shine 40
shading {mode}
push move {cx} {cy} 0 rotate x 60
box ground -400 0 400 800 10 800
sphere ball 0 45 0 40
sphere chrome -50 30 -40 25
pop
generate_rayfiles
save frame.png
"""
CASES = {
    "orthographic flat": dict(camera="", light="0.5 0.8 0.6", mode="flat"),
    "orthographic smooth": dict(camera="", light="-0.4 0.9 0.3", mode="raytrace"),
    "perspective": dict(camera="camera 80 300 500 80 60 0", light="0.3 1 0.5", mode="phong"),
}


def _povray(*args: str, cwd: Path) -> str:
    """POV-Ray as a user runs it (no display: a test machine has none); its log."""
    povray = shutil.which("povray")
    assert povray, "POV-Ray is needed: apt-get install povray (.ci/run installs it)"
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    run = subprocess.run([povray, *args], cwd=cwd, capture_output=True, text=True,
                         timeout=300, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    log = run.stdout + run.stderr
    assert not re.search(r"warning:|possible (parse )?error", log, re.IGNORECASE), log
    return log


def _picture(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _within_2(ours: np.ndarray, theirs: np.ndarray) -> float:
    """The share of pixels whose every channel is within 2 of Moviola's."""
    assert ours.shape == theirs.shape
    return float((np.abs(ours.astype(int) - theirs.astype(int)).max(axis=2) <= 2).mean())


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
                                                "shading raytrace"), tmp_path, steps=60,
                                 background=(40, 80, 160))
    assert [p.name for p in ours.written] == ["frame.png", "frame.pov", "frame.ini"]
    _povray("frame.ini", cwd=tmp_path)  # no flag: the INI says size, gamma, output
    theirs = _picture(tmp_path / "frame-povray.png")
    traced = ours.image
    assert _within_2(traced, theirs) >= 0.99, _within_2(traced, theirs)
    for mine, other in zip(_masks(traced), _masks(theirs), strict=True):
        assert mine.sum() > 100 and other.sum() > 100  # both are really there
        assert outlines_agree(mine, other) >= 0.99, outlines_agree(mine, other)
    # The scene alone holds the colours (only the size is POV-Ray's to be told).
    _povray("frame.pov", f"+W{width}", f"+H{height}", "+Oplain.png", cwd=tmp_path)
    assert _within_2(traced, _picture(tmp_path / "plain.png")) >= 0.99


GLASS = """
screen 160 120
ambient 50 50 50
light sun 0.3 0.4 1 255 255 255
constants ground 0 0 0  0.1 0.8 0  0 0 0
constants glass 0.02 0.04 0.8 0.02 0.05 0.8 0.02 0.06 0.8
finish glass transmit 0.9 ior 1.5 shine 20
shading raytrace
push move 80 50 0 rotate x 60
box ground -400 0 400 800 10 800
sphere glass 0 45 0 40
pop
generate_rayfiles
save frame.png
"""


def test_a_glass_balls_highlight_is_as_bright_in_povray(tmp_path: Path) -> None:
    """Moviola's glass shows (1 - T) of its Phong highlight; POV-Ray adds a highlight unscaled
    by the pigment's transmit, so the export gives it that share itself (at T = 0.9 and
    shine 20 the highlight covers a few percent of the picture, ten times too bright if
    not)."""
    ours = moviola.render_source(GLASS, tmp_path, steps=60)
    _povray("frame.ini", cwd=tmp_path)
    theirs = _picture(tmp_path / "frame-povray.png")
    ball = ours.image.astype(int)[40:110, 40:120]
    assert ball.max() - np.median(ball) > 10  # the highlight is there
    assert _within_2(ours.image, theirs) >= 0.99, _within_2(ours.image, theirs)


def test_the_mirror_reflects_the_background_in_povray_as_in_moviola(tmp_path: Path) -> None:
    source = SCENE.format(w=160, h=120, cx=80, cy=50, camera="", light="0.3 1 0.5",
                          mode="raytrace")
    sky = (40, 80, 160)
    ours = moviola.render_source(source, tmp_path, steps=60, background=sky)
    _povray("frame.ini", cwd=tmp_path)
    theirs = _picture(tmp_path / "frame-povray.png")
    # The chrome ball (left of the red one, grey itself) reflects the sky above it: blue.
    image = ours.image.astype(int)
    chrome = (image[..., 2] > image[..., 1] + 30) & (image[..., 2] != sky[2])
    chrome[:, 60:] = False
    assert chrome.sum() > 200 and image[chrome][:, 2].mean() > 1.5 * image[chrome][:, 1].mean()
    near = np.abs(theirs[chrome].astype(int) - image[chrome]).max(axis=1) <= 2
    assert near.mean() >= 0.9, near.mean()  # its highlight's edge differs a little


def test_povray_renders_every_frame_of_an_exported_animation_from_its_ini(
        tmp_path: Path) -> None:
    source = ("frames 4\nbasename spin\nvary k 0 3 0 1\n"
              + SCENE.format(w=80, h=60, cx=40, cy=25, camera="", light="0.5 0.8 0.6",
                             mode="raytrace").replace("rotate x 60",
                                                      "rotate x 60 rotate y 90 k")
              ).replace("save frame.png", "")
    ours = moviola.render_source(source, tmp_path, steps=40, format="pov")
    anim = tmp_path / "anim"
    assert {anim / "spin.pov", anim / "spin.ini"} <= set(ours.written)
    _povray("spin.ini", cwd=anim)
    for index, frame in enumerate(ours.frames):
        theirs = _picture(anim / f"spin-povray{index}.png")
        assert _within_2(frame, theirs) >= 0.99, (index, _within_2(frame, theirs))
    assert not np.array_equal(ours.frames[0], ours.frames[3])  # they do move


def test_anti_aliasing_is_povrays_too(tmp_path: Path) -> None:
    """POV-Ray's method 1 with threshold 0 traces each pixel's N x N grid of Moviola's and
    its centre as well: the pixels away from edges agree within 2, edges nearly."""
    source = SCENE.format(w=160, h=120, cx=80, cy=50, camera="", light="0.5 0.8 0.6",
                          mode="raytrace")
    ours = moviola.render_source(source, tmp_path, steps=60, aa=3)
    ini = (tmp_path / "frame.ini").read_text()
    assert "Antialias_Depth=3" in ini and "Jitter=Off" in ini
    _povray("frame.ini", cwd=tmp_path)
    assert _within_2(ours.image, _picture(tmp_path / "frame-povray.png")) >= 0.98


def test_smooth_modes_export_normals_and_flat_ones_do_not(tmp_path: Path) -> None:
    source = SCENE.format(w=40, h=30, cx=20, cy=10, camera="", light="0 1 1", mode="{}")
    for mode, normals in (("flat", False), ("gouraud", True), ("raytrace", True)):
        moviola.render_source(source.format(mode), tmp_path, steps=10)
        text = (tmp_path / "frame.pov").read_text()
        assert text.startswith("#version 3.7;")
        assert ("normal_vectors" in text) == normals
        assert text.count("mesh2 {") == 3  # one per material


def test_the_cli_writes_a_scene_per_frame_with_format_pov(tmp_path: Path) -> None:
    script = tmp_path / "spin.mdl"
    script.write_text("frames 3\nbasename spin\nvary k 0 2 0 1\nscreen 30 30\n"
                      "push move 15 15 0 rotate y 90 k box -5 5 5 10 10 10 pop\n")
    run = subprocess.run(["python", "-m", "moviola", "render", str(script), "-o",
                          str(tmp_path / "out"), "--format", "pov"], capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    anim = tmp_path / "out" / "anim"
    scenes = sorted(anim.glob("spin0*.pov"))
    assert [p.name for p in scenes] == ["spin000.pov", "spin001.pov", "spin002.pov"]
    assert scenes[0].read_text() != scenes[2].read_text()
    assert not (tmp_path / "out" / "spin.gif").exists()
    assert '#include concat("spin", str(frame_number, -3, 0), ".pov")' in (
        anim / "spin.pov").read_text()
    ini = (anim / "spin.ini").read_text()
    for line in ("Initial_Frame=0", "Final_Frame=2", "Width=30", "Height=30",
                 "File_Gamma=sRGB", "Display=Off", 'Input_File_Name="spin.pov"'):
        assert line in ini.splitlines()
    for line in ("wrote 3 POV-Ray scenes: ", "/anim/spin000.pov … spin002.pov",
                 "/anim/spin.pov\n", "/anim/spin.ini\n"):  # every file is listed
        assert line in run.stderr, run.stderr


def test_a_rerun_with_format_pov_exports_frames_kept_without_their_scene(
        tmp_path: Path) -> None:
    """A frame is current only if its scene is there with the frame's key: frames rendered
    without --format pov, or whose scene is from an earlier script, are exported again."""
    script = tmp_path / "spin.mdl"
    script.write_text("frames 3\nbasename spin\nvary k 0 2 0 1\nscreen 30 30\n"
                      "push move 15 15 0 rotate y 90 k box -5 5 5 10 10 10 pop\n")
    out = tmp_path / "out"
    moviola.render_file(script, out)
    exported = moviola.render_file(script, out, format="pov")
    assert exported.reused == [] and (out / "anim" / "spin001.pov").is_file()
    again = moviola.render_file(script, out, format="pov")
    assert again.reused == [0, 1, 2]
    (out / "anim" / "spin001.pov").write_text("#version 3.7;\n// moviola-key: stale\n")
    assert moviola.render_file(script, out, format="pov").reused == [0, 2]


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


TEXTURED = """
screen 160 120
{camera}
shading raytrace
push move 80 60 0 rotate x -20 rotate y 25
texture q.png -50.3 -40.2 0 40.7 -40.2 0 40.7 45.1 0 -50.3 45.1 0
pop
generate_rayfiles
save frame.png
"""


@pytest.mark.parametrize("camera", ["", "camera 60 80 300 80 60 0"])
def test_povray_renders_the_exported_texture_as_moviola_traces_it(camera: str,
                                                                  tmp_path: Path) -> None:
    """The quad's mesh2 has its uv_vectors and uv_indices, its texture an image_map with
    uv_mapping of the image written beside the scene; POV-Ray's picture (its INI file, no
    flag) is Moviola's within 2 per channel on at least 99% of the pixels (the image is
    magnified: POV-Ray has no mip levels)."""
    from textured import quadrants

    quadrants(tmp_path / "q.png")
    ours = moviola.render_source(TEXTURED.format(camera=camera), tmp_path,
                                 mesh_path=[tmp_path])
    text = (tmp_path / "frame.pov").read_text()
    for word in ("uv_vectors", "uv_indices", "uv_mapping", "image_map"):
        assert word in text
    image = re.search(r'png "([^"]+)"', text)
    assert image and (tmp_path / image.group(1)) in ours.written
    _povray("frame.ini", cwd=tmp_path)
    theirs = _picture(tmp_path / "frame-povray.png")
    drawn = ours.image.any(axis=2) | theirs.any(axis=2)
    assert drawn.sum() > 4000
    assert _within_2(ours.image, theirs) >= 0.99, _within_2(ours.image, theirs)
    assert _within_2(ours.image[drawn][None], theirs[drawn][None]) >= 0.99  # on the quad too
