"""Pictures on surfaces, end to end (MDL.md, Textures): where an image lands for each order of
its corners, in both renderers; lighting; textured OBJ models and their libraries; files that
cannot be used; frame keys; the command-line flags with textures; the Scene method."""

from __future__ import annotations

import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import moviola
from moviola.compiler import compile_source
from moviola.output import keys
from moviola.settings import Limits, RenderSettings
from textured import QUADRANTS, UNLIT, at, corners_text, pixel, quadrants, textured_model

ROOT = Path(__file__).resolve().parent.parent
CORNERS = [(40.3, 30.2, 0.0), (170.3, 30.2, 0.0), (170.3, 180.2, 0.0), (40.3, 180.2, 0.0)]
MODES = ["flat", "gouraud", "phong", "raytrace"]


def render(folder: Path, body: str, mode: str = "phong", size: int = 200,
           **options: object) -> np.ndarray:
    source = f"screen {size} {size}\n{UNLIT}shading {mode}\n{body}\n"
    return moviola.render_source(source, mesh_path=[folder], **options).image


def assert_quadrants(image: np.ndarray, corners: list[tuple[float, float, float]]) -> None:
    """Each quadrant's colour at the centre the corners give it (give or take one: t / 255
    times 255 in floating point)."""
    for (u, v), rgb in QUADRANTS.items():
        x, y, _ = at(corners, u, v)
        got = pixel(image, x, y)
        assert max(abs(a - b) for a, b in zip(got, rgb, strict=True)) <= 1, ((u, v), got, rgb)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("turn", [0, 1, 2, 3])
def test_quadrants_land_where_the_corners_say(tmp_path: Path, mode: str, turn: int) -> None:
    """The corners in order, and rotated: corner 0 always holds the image's bottom-left."""
    quadrants(tmp_path / "q.png")
    corners = CORNERS[turn:] + CORNERS[:turn]
    image = render(tmp_path, f"texture q.png {corners_text(corners)}", mode)
    assert_quadrants(image, corners)
    x, y, _ = at(corners, -0.1, 0.5)  # outside the quad: background
    assert pixel(image, x, y) == (0, 0, 0)


@pytest.mark.parametrize("mode", ["phong", "raytrace"])
def test_a_mirrored_order_shows_the_image_from_behind(tmp_path: Path, mode: str) -> None:
    """Corners listed clockwise (seen from +z) face away: the rasterizer culls the quad, as
    every back face; turned round (rotate y 180 about its middle), it is seen from its front,
    the image mirrored by the listing and mirrored back by the turn."""
    quadrants(tmp_path / "q.png")
    mirrored = [CORNERS[1], CORNERS[0], CORNERS[3], CORNERS[2]]
    if mode == "phong":
        away = render(tmp_path, f"texture q.png {corners_text(mirrored)}", mode)
        assert not away.any()
    cx = (CORNERS[0][0] + CORNERS[1][0]) / 2
    turned = render(tmp_path, f"push move {cx} 0 0 rotate y 180 move {-cx} 0 0\n"
                    f"texture q.png {corners_text(mirrored)}\npop", mode)
    seen = [(2 * cx - x, y, -z) for x, y, z in mirrored]  # where the turn puts the corners
    assert_quadrants(turned, seen)


def test_a_white_texel_facing_the_light_is_white_and_lit_as_untextured(tmp_path: Path) -> None:
    """ka = kd = texel / 255, ks 0.5: under the default light and ambient a white texture
    facing the light is white; a grey one is lit as a grey material would be."""
    white = tmp_path / "white.png"
    Image.fromarray(np.full((4, 4, 3), 255, np.uint8)).save(white)
    grey = tmp_path / "grey.png"
    Image.fromarray(np.full((4, 4, 3), 100, np.uint8)).save(grey)
    light = "light sun 0 0 1 255 255 255\n"
    for mode in MODES:
        source = (f"screen 60 30\n{light}shading {mode}\n"
                  "texture white.png 0 0 0 29 0 0 29 29 0 0 29 0\n"
                  "texture grey.png 30 0 0 59 0 0 59 29 0 30 29 0\n")
        image = moviola.render_source(source, mesh_path=[tmp_path]).image
        assert pixel(image, 15, 15) == (255, 255, 255)
        k = 100 / 255
        plain = moviola.render_source(
            f"screen 60 30\n{light}shading {mode}\n"
            f"constants g {k} {k} 0.5 {k} {k} 0.5 {k} {k} 0.5\nbox g 30 29 0 30 30 1\n").image
        assert abs(pixel(image, 45, 15)[0] - pixel(plain, 45, 15)[0]) <= 1


def test_wireframe_draws_the_quads_edges(tmp_path: Path) -> None:
    quadrants(tmp_path / "q.png")
    image = render(tmp_path, f"texture q.png {corners_text(CORNERS)}", "wireframe")
    assert pixel(image, 40, 100) == (255, 255, 255)  # the left edge
    assert pixel(image, 80, 60) == (0, 0, 0)  # inside: nothing filled


# --- textured OBJ models --------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["flat", "phong", "raytrace"])
def test_a_textured_obj_is_coloured_by_its_library(tmp_path: Path, mode: str) -> None:
    """The picture square shows the image upright (vt (0, 0) its bottom-left), the paint
    square its Kd colour: ka = kd = Kd, so under the white ambient light 255 Kd."""
    textured_model(tmp_path)
    result = moviola.render_source(f"screen 300 120\n{UNLIT}shading {mode}\n"
                                   "push move 10 10 0 scale 100 100 1\nmesh :model.obj\npop\n",
                                   mesh_path=[tmp_path])
    assert not result.warnings
    square = [(10, 10, 0), (110, 10, 0), (110, 110, 0), (10, 110, 0)]
    assert_quadrants(result.image, square)
    assert max(abs(a - b) for a, b in zip(pixel(result.image, 210, 60),
                                         (51, 102, 153), strict=True)) <= 1


def test_a_constants_name_on_the_mesh_wins_over_its_materials(tmp_path: Path) -> None:
    textured_model(tmp_path)
    image = moviola.render_source("screen 300 120\n" + UNLIT + "constants gold 1 1 0 "
                                  "0.8 0.8 0 0.2 0.2 0\npush move 10 10 0 scale 100 100 1\n"
                                  "mesh gold :model.obj\npop\n", mesh_path=[tmp_path]).image
    assert pixel(image, 35, 35) == pixel(image, 85, 85) == pixel(image, 210, 60) == (
        255, 204, 51)


def test_the_die_example_is_upright() -> None:
    """examples/models/die.obj from the front: the face with one pip (its pip red, its
    arrow at the top), seen through its centre column."""
    source = ("screen 100 100\n" + UNLIT + "push move 50 50 0 scale 40 40 40\n"
              "mesh :examples/models/die.obj\npop\n")
    image = moviola.render_source(source, mesh_path=[ROOT]).image
    column = image[:, 50].astype(int)
    red = np.flatnonzero((column[:, 0] > 120) & (column[:, 2] < 80) & (column[:, 1] < 80))
    pip = [r for r in red if 40 <= r <= 60]
    arrow = [r for r in red if 10 <= r < 40]
    assert pip and arrow  # the arrow is above the pip: the image's top at the face's top
    assert not [r for r in red if 60 < r <= 90]


@pytest.mark.parametrize(("case", "message"), [
    ("no library", "material library 'model.mtl' not found"),
    ("no image", "image 'nothere.png' not found"),
    ("broken image", "damaged or unreadable image"),
])
def test_a_missing_or_broken_library_or_image_is_a_warning(tmp_path: Path, case: str,
                                                           message: str) -> None:
    textured_model(tmp_path, image="nothere.png" if case == "no image" else "quads.png")
    if case == "no library":
        (tmp_path / "model.mtl").unlink()
    if case == "broken image":
        (tmp_path / "quads.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    result = moviola.render_source(f"screen 300 120\n{UNLIT}push move 10 10 0 scale 100 100 1"
                                   "\nmesh :model.obj\npop\n", mesh_path=[tmp_path])
    assert any(message in w.message for w in result.warnings), result.warnings
    expected = (51, 102, 153) if case != "no library" else (50, 50, 50)
    # the paint square keeps its Kd unless its library is gone (then: the default material)
    assert max(abs(a - b) for a, b in zip(pixel(result.image, 210, 60), expected,
                                         strict=True)) <= 1


def test_a_library_or_image_outside_the_script_folders_is_not_read(tmp_path: Path) -> None:
    outside, inside = tmp_path / "outside", tmp_path / "inside"
    outside.mkdir()
    inside.mkdir()
    quadrants(outside / "secret.png")
    textured_model(inside, image="../outside/secret.png")
    script = inside / "s.mdl"
    script.write_text(f"screen 300 120\n{UNLIT}push move 10 10 0 scale 100 100 1\n"
                      "mesh :model.obj\npop\n")
    result = moviola.render_file(script)
    assert any("outside the folders a script may read" in w.message for w in result.warnings)
    assert pixel(result.image, 35, 35) == (255, 255, 255)  # its Kd, not the secret image
    anywhere = moviola.render_file(script, allow_anywhere=True)
    assert not anywhere.warnings and pixel(anywhere.image, 35, 35)[0] >= 229


# --- files that cannot be used -------------------------------------------------------------


def _png_header(width: int, height: int) -> bytes:
    """A PNG that claims ``width`` x ``height`` in its header and holds no real pixels."""
    def chunk(tag: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + tag + data
                + struct.pack(">I", zlib.crc32(tag + data)))
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", b"not zlib")
            + chunk(b"IEND", b""))


@pytest.mark.parametrize(("write", "message"), [
    (lambda p: p.write_bytes(b"GIF89a not really"), "not an image Moviola reads"),
    (lambda p: p.write_bytes(_png_header(8, 8)), "damaged or unreadable image"),
    (lambda p: p.write_bytes(_png_header(60000, 60000)), "larger than the limit"),
    (lambda p: p.write_bytes(_png_header(3000, 3000)), "3000x3000, more than the limit"),
])
def test_an_unusable_image_is_an_error_at_its_name(tmp_path: Path, write: object,
                                                   message: str) -> None:
    """Refused by the pixel limit before anything is decoded: the 'huge' files hold no
    pixel data at all, so decoding them would fail differently."""
    write(tmp_path / "bad.png")  # type: ignore[operator]
    script = tmp_path / "s.mdl"
    script.write_text("sphere 250 250 0 10\ntexture bad.png 0 0 0 9 0 0 9 9 0 0 9 0\n")
    run = subprocess.run([sys.executable, "-m", "moviola", "render", str(script), "-o",
                          str(tmp_path / "out"), "--max-pixels", "4000000"],
                         capture_output=True, text=True)
    assert run.returncode == 65, run.stderr
    assert f"{script}:2:1: error:" in run.stderr and message in run.stderr, run.stderr
    assert "Traceback" not in run.stderr and not (tmp_path / "out").exists()


def test_a_texture_outside_the_script_folders_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "inside").mkdir()
    quadrants(tmp_path / "secret.png")
    (tmp_path / "inside" / "link.png").symlink_to(tmp_path / "secret.png")
    for name in ("../secret.png", "link.png"):
        with pytest.raises(moviola.CompileError, match="outside the folders a script may read"):
            compile_source(f"texture {name} 0 0 0 9 0 0 9 9 0 0 9 0\n", "s.mdl",
                           script_dir=tmp_path / "inside", cwd=tmp_path / "inside")
    with pytest.raises(moviola.CompileError, match="image file 'none.png' not found"):
        compile_source("texture none.png 0 0 0 9 0 0 9 9 0 0 9 0\n", "s.mdl",
                       cwd=tmp_path)
    with pytest.raises(moviola.CompileError, match="unsupported image file type '.txt'"):
        compile_source("texture notes.txt 0 0 0 9 0 0 9 9 0 0 9 0\n", "s.mdl", cwd=tmp_path)


def test_an_animated_gif_gives_its_first_frame(tmp_path: Path) -> None:
    frames = [Image.new("RGB", (8, 8), c) for c in ((200, 0, 0), (0, 0, 200))]
    frames[0].save(tmp_path / "anim.gif", save_all=True, append_images=frames[1:])
    image = render(tmp_path, "texture anim.gif 0 0 0 99 0 0 99 99 0 0 99 0")
    assert pixel(image, 50, 50)[0] > 150 and pixel(image, 50, 50)[2] < 50


# --- frame keys and flags -------------------------------------------------------------------


def test_the_frame_keys_follow_the_images_contents(tmp_path: Path) -> None:
    quadrants(tmp_path / "q.png")
    textured_model(tmp_path)
    source = ("frames 2\nbasename k\ntexture q.png 0 0 0 9 0 0 9 9 0 0 9 0\n"
              "mesh :model.obj\n")
    settings = RenderSettings(output_dir=tmp_path)

    def frame_keys() -> list[str]:
        from moviola import preflight

        program = compile_source(source, "s.mdl", cwd=tmp_path)
        return keys.frame_keys(program, settings, preflight.check(program, settings))

    first = frame_keys()
    quadrants(tmp_path / "q.png", size=32)  # same path, other pixels
    second = frame_keys()
    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(tmp_path / "quads.png")  # the .mtl's
    third = frame_keys()
    assert len({first[0], second[0], third[0]}) == 3


def test_size_aa_and_background_with_a_texture(tmp_path: Path) -> None:
    quadrants(tmp_path / "q.png")
    body = f"texture q.png {corners_text(CORNERS)}"
    big = moviola.render_source(f"screen 200 200\n{UNLIT}{body}\n", mesh_path=[tmp_path],
                                size=(400, 400)).image  # --size: the picture scaled twice
    assert_quadrants(big, [(2 * x, 2 * y, z) for x, y, z in CORNERS])
    smooth = render(tmp_path, body, aa=3)
    assert_quadrants(smooth, CORNERS)
    edge = pixel(smooth, 40, 100)  # the left edge is a blend of red-yellow and black
    assert 0 < edge[0] < 200
    backed = render(tmp_path, body, background=(10, 20, 30))
    assert_quadrants(backed, CORNERS)
    assert pixel(backed, 10, 10) == (10, 20, 30)
    traced = render(tmp_path, body, "raytrace", aa=2, background=(10, 20, 30))
    assert_quadrants(traced, CORNERS)
    assert pixel(traced, 10, 10) == (10, 20, 30)


def test_scene_texture_draws_what_the_script_draws(tmp_path: Path) -> None:
    path = quadrants(tmp_path / "q.png")
    scene = moviola.Scene(200, 200, shading="phong")
    scene.texture(path, *CORNERS)
    script = moviola.render_source(f"screen 200 200\nshading phong\ntexture q.png "
                                   f"{corners_text(CORNERS)}\n", mesh_path=[tmp_path]).image
    assert np.array_equal(scene.image(), script)
    with pytest.raises(ValueError, match="texture corner 3 must be three numbers"):
        scene.texture(path, *CORNERS[:3], (1, 2))
    with pytest.raises(ValueError, match="not found"):
        scene.texture(tmp_path / "none.png", *CORNERS)
    with pytest.raises(ValueError, match="unsupported image file type"):
        scene.texture(tmp_path / "q.txt", *CORNERS)


def test_limits_reach_the_texture_loader(tmp_path: Path) -> None:
    quadrants(tmp_path / "q.png", size=64)
    with pytest.raises(moviola.CompileError, match="64x64, more than the limit of 1000"):
        moviola.render_source("screen 20 20\ntexture q.png 0 0 0 9 0 0 9 9 0 0 9 0\n",
                              mesh_path=[tmp_path], limits=Limits(max_pixels=1000))


def test_the_tutorials_texture_step_draws_its_picture() -> None:
    """docs/tutorial.md's step 12 is a script and the picture under it: that picture is what
    the script draws (as the docs render it: 40 steps)."""
    text = (ROOT / "docs" / "tutorial.md").read_text(encoding="utf-8")
    step = text.split("## 12. Pictures on surfaces", 1)[1]
    script = step.split("```mdl\n", 1)[1].split("```", 1)[0]
    image = moviola.render_source(script, mesh_path=[ROOT], steps=40).image
    with Image.open(ROOT / "docs" / "images" / "tut_12_textures.png") as im:
        shown = np.asarray(im.convert("RGB"))
    differ = np.abs(image.astype(int) - shown.astype(int)).max(axis=2) > 2
    assert differ.mean() <= 0.001


def test_an_outside_library_is_refused_alike_whether_or_not_it_exists(tmp_path: Path) -> None:
    """No oracle: a library named outside the script's folders gets the same warning whether
    a file is there or not."""
    inside = tmp_path / "inside"
    inside.mkdir()
    said = []
    for exists in (True, False):
        textured_model(inside, library="../lib.mtl")
        (inside / "model.mtl").rename(tmp_path / "lib.mtl")
        if not exists:
            (tmp_path / "lib.mtl").unlink()
        script = inside / "s.mdl"
        script.write_text("mesh :model.obj\n")
        said.append([w.message for w in moviola.render_file(script).warnings])
    assert said[0] == said[1] and "outside the folders" in said[0][0]
