"""Picking: what drew a pixel, on scenes where the answer is known."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import moviola
from naive import Matrix, naive_matrix, naive_rotate

SPHERE = """screen 101 101
constants red 0.3 0.9 0.5 0.05 0.1 0.3 0.05 0.1 0.3
shading phong
sphere red 50 50 10 40
line 0 95 60 100 95 60
"""


def _product(*matrices: Matrix) -> np.ndarray:
    out = np.eye(4)
    for m in matrices:
        out = out @ np.array(m)
    return out


def test_the_centre_of_a_sphere_is_its_command_on_its_line() -> None:
    rendering = moviola.render_source(SPHERE, filename="ball.mdl")
    picked = rendering.pick(50, 50)
    assert picked is not None
    assert (picked.command, picked.line, picked.column, picked.file) == ("sphere", 4, 1,
                                                                        "ball.mdl")
    assert picked.text == "sphere red 50 50 10 40"
    assert picked.depth == pytest.approx(50.0, abs=0.05)  # z of the centre plus the radius
    assert picked.normal is not None
    assert np.allclose(picked.normal, (0, 0, 1), atol=1e-3)
    assert picked.color == tuple(int(c) for c in rendering.image[50, 50])
    assert (picked.coords, picked.shading) == ("stack top", "phong")
    assert np.array_equal(picked.matrix, np.eye(4))


def test_every_pixel_of_a_phong_sphere_has_the_spheres_normal() -> None:
    rendering = moviola.render_source(SPHERE)
    for x, y in [(30, 30), (50, 20), (75, 60), (22, 50), (60, 85)]:
        picked = rendering.pick(x, y)
        assert picked is not None and picked.normal is not None
        dx, dy = x - 50.0, (100 - y) - 50.0
        truth = np.array([dx, dy, math.sqrt(40 * 40 - dx * dx - dy * dy)]) / 40
        angle = math.degrees(math.acos(min(1.0, float(np.dot(picked.normal, truth)))))
        assert angle < 1.0, (x, y, angle)
        assert picked.depth == pytest.approx(10 + 40 * truth[2], abs=0.2)


def test_a_line_has_no_normal_and_the_background_no_command() -> None:
    rendering = moviola.render_source(SPHERE)
    line = rendering.pick(20, 5)
    assert line is not None and (line.command, line.line, line.normal) == ("line", 5, None)
    assert line.depth == 60.0
    assert rendering.pick(2, 50) is None
    with pytest.raises(ValueError, match=r"pixel \(101, 0\) is outside the 101x101 picture"):
        rendering.pick(101, 0)


BOX = """screen 200 200
push
move 100 100 0
rotate x 30
rotate y 40
box -40 40 40 80 80 80
pop
"""


def test_a_flat_box_face_has_its_exact_normal_and_the_stack_top_in_force() -> None:
    rendering = moviola.render_source(BOX)
    top = _product(naive_matrix("move", 100, 100, 0), naive_matrix("rotate", "x", 30),
                   naive_matrix("rotate", "y", 40))
    front = [naive_rotate("x", 30, naive_rotate("y", 40, n))
             for n in [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]]
    front = [n for n in front if n[2] > 0]
    seen = set()
    for y in range(40, 170, 7):
        for x in range(40, 170, 7):
            picked = rendering.pick(x, y)
            if picked is None:
                continue
            assert picked.command == "box" and picked.line == 6 and picked.shading == "flat"
            assert np.allclose(picked.matrix, top, atol=1e-12)
            assert picked.normal is not None
            errors = [max(abs(a - b) for a, b in zip(picked.normal, n, strict=True))
                      for n in front]
            assert min(errors) < 1e-9
            seen.add(int(np.argmin(errors)))
    assert seen == {0, 1, 2}  # each of its three front faces was picked


def test_a_shape_in_a_saved_coordinate_system_says_so() -> None:
    source = ("push\nmove 100 0 0\nsave_coord_system moved\npop\nrotate z 10\n"
              "box 100 300 0 50 50 10 moved\n")
    picked = moviola.render_source(source).pick(225, 225)
    assert picked is not None and picked.coords == "moved"
    assert np.allclose(picked.matrix, np.array(naive_matrix("move", 100, 0, 0)))


def test_a_legacy_script_has_its_global_matrix() -> None:
    source = "ident\nmove 10 0 0\nbox 100 300 0 50 50 10\napply\n"
    picked = moviola.render_source(source).pick(135, 225)
    assert picked is not None and picked.command == "box" and picked.line == 3
    assert picked.coords == "global matrix"
    assert np.allclose(picked.matrix, np.array(naive_matrix("move", 10, 0, 0)))


def test_a_pick_in_an_animation_is_in_the_frame_asked_for() -> None:
    source = "frames 3 basename b\nvary k 0 2 0 1\nmove 0 0 0 k\nmove 0 0 100 k\n" \
             "sphere 250 250 0 50\n"
    rendering = moviola.render_source(source)
    depths = [rendering.pick(250, 250, frame=f).depth for f in range(3)]  # type: ignore[union-attr]
    assert depths == pytest.approx([50.0, 100.0, 150.0], abs=0.05)
    with pytest.raises(ValueError, match="frame 3 is not one of this rendering's frames"):
        rendering.pick(250, 250, frame=3)


def test_a_camera_pick_has_the_inverse_distance() -> None:
    picked = moviola.render_source("camera 0 0 300 0 0 0\nsphere 0 0 0 50\n").pick(250, 250)
    assert picked is not None and picked.depth == pytest.approx(1 / 250, rel=1e-3)


def test_a_pick_as_plain_values() -> None:
    picked = moviola.render_source(SPHERE).pick(50, 50)
    assert picked is not None
    data = picked.as_dict()
    assert data["command"] == "sphere" and data["matrix"] == np.eye(4).tolist()
    assert len(data["normal"]) == 3  # type: ignore[arg-type]


def test_no_pick_asked_costs_nothing() -> None:
    """Without a pick nothing of picking is loaded, drawn or kept."""
    code = ("import sys, moviola\n"
            "r = moviola.render_source('sphere 250 250 0 100')\n"
            "print(any(m.startswith('moviola.teach') for m in sys.modules), r._picker)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.split() == ["False", "None"]


def _decoded(b64: str) -> np.ndarray:
    import base64
    import io

    from PIL import Image

    with Image.open(io.BytesIO(base64.b64decode(b64))) as im:
        return np.asarray(im.convert("RGB"))


def test_the_pick_maps_say_what_a_pick_says_at_every_pixel() -> None:
    from moviola import preflight
    from moviola.compiler import compile_source
    from moviola.render import views
    from moviola.settings import RenderSettings
    from moviola.teach.pickmaps import DEPTH_LEVELS, pick_maps

    program = compile_source(SPHERE, "ball.mdl")
    settings = RenderSettings(write_files=False)
    maps = pick_maps(program, 0, settings, preflight.check(program, settings), SPHERE)
    ids = views.decode_ids(_decoded(maps["ids"]))
    depth = _decoded(maps["depth"])
    normals = views.decode_normals(_decoded(maps["normals"]))
    lo, hi = maps["depth_range"]
    rendering = moviola.render_source(SPHERE, filename="ball.mdl")
    for x, y in [(50, 50), (30, 30), (75, 60), (20, 5), (2, 50)]:
        picked = rendering.pick(x, y)
        k = int(ids[y, x])
        if picked is None:
            assert k == 0
            continue
        row = maps["commands"][k - 1]
        assert (row["command"], row["line"], row["text"]) == (picked.command, picked.line,
                                                              picked.text)
        assert row["coords"] == picked.coords and row["matrix"] == picked.matrix.tolist()
        z = lo + (int(depth[y, x, 0]) * 256 + int(depth[y, x, 1])) / DEPTH_LEVELS * (hi - lo)
        assert z == pytest.approx(picked.depth, abs=(hi - lo) / DEPTH_LEVELS)
        if picked.normal is not None:
            assert row["normal"] and np.abs(normals[y, x] - picked.normal).max() < 0.02
