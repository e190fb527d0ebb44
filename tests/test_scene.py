"""The Python scene API: the same engine as MDL, so a Scene and its script give the same bytes."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

import moviola
import ppm
from moviola.program import ops
from moviola.scene import Scene

MODELS = Path(__file__).resolve().parent.parent / "examples" / "models"

SCRIPT = """
screen 120 100
constants red 0.3 0.9 0.8  0.05 0.1 0.3  0.05 0.1 0.3
light key 0.5 0.75 1 255 240 220
light rim -1 0.2 0.3 40 60 160
ambient 30 30 30
shading phong
push
  move 60 50 0
  rotate y 30
  rotate X 20
  sphere red 0 0 0 30
  save_coord_system here
  push
    scale 1 0.5 1
    box -50 40 0 20 20 20
    torus red 0 -30 0 5 25 here
  pop
  shading gouraud
  cylinder 30 0 0 10 20
  cone red -30 0 0 10 20
  pyramid -30 -30 0 20 20
  mesh :octahedron
pop
shading wireframe
sphere 20 80 0 15
line 0 0 0 here 120 100 0
circle 60 50 0 45
hermite 10 10 110 10 50 200 50 -200
bezier 10 90 40 120 80 60 110 90
qbezier 10 50 60 100 110 50
"""


def scene_like_script() -> moviola.Scene:
    s = moviola.Scene(120, 100, shading="phong", steps=24)
    red = s.material("red", ka=(0.3, 0.05, 0.05), kd=(0.9, 0.1, 0.1), ks=(0.8, 0.3, 0.3))
    s.light("key", direction=(0.5, 0.75, 1), color=(255, 240, 220))
    s.light("rim", direction=(-1, 0.2, 0.3), color=(40, 60, 160))
    s.ambient(30, 30, 30)
    with s.push():
        s.move(60, 50, 0)
        s.rotate("y", 30)
        s.rotate("X", 20)
        s.sphere(0, 0, 0, 30, material=red)
        s.save_coord_system("here")
        with s.push():
            s.scale(1, 0.5, 1)
            s.box(-50, 40, 0, 20, 20, 20)
            s.torus(0, -30, 0, 5, 25, material="red", coords="here")
        s.shading("gouraud")
        s.cylinder(30, 0, 0, 10, 20)
        s.cone(-30, 0, 0, 10, 20, material=red)
        s.pyramid(-30, -30, 0, 20, 20)
        s.mesh(MODELS / "octahedron")
    s.shading("wireframe")
    s.sphere(20, 80, 0, 15)
    s.line(0, 0, 0, 120, 100, 0, start_coords="here")
    s.circle(60, 50, 0, 45)
    s.hermite(10, 10, 110, 10, 50, 200, 50, -200)
    s.bezier(10, 90, 40, 120, 80, 60, 110, 90)
    s.qbezier(10, 50, 60, 100, 110, 50)
    return s


def test_scene_and_script_give_identical_bytes() -> None:
    image = scene_like_script().image()
    expected = moviola.compile_source(SCRIPT, script_dir=MODELS)
    assert np.array_equal(image, moviola.render_program(expected, steps=24).image)
    assert image.shape == (100, 120, 3) and image.dtype == np.uint8
    assert image.any(), "the scene draws something"


def test_scene_program_has_the_compilers_ops() -> None:
    program = scene_like_script().program()
    compiled = moviola.compile_source(SCRIPT, script_dir=MODELS)
    assert program.ops == compiled.ops
    assert program.lights == compiled.lights
    assert (program.width, program.height, program.ambient) == (120, 100, (30.0, 30.0, 30.0))


def test_push_context_restores_the_stack() -> None:
    s = moviola.Scene(50, 50)
    s.move(1, 2, 3)
    before = s.transform.copy()
    with s.push() as same:
        assert same is s and s.depth == 2
        s.rotate("z", 45)
        s.scale(2, 2, 2)
        assert not np.allclose(s.transform, before)
    assert s.depth == 1
    assert np.array_equal(s.transform, before)
    assert [type(op) for op in s.program().ops] == [
        ops.Move, ops.Push, ops.Rotate, ops.Scale, ops.Pop]


def test_push_without_with_pushes_now() -> None:
    s = moviola.Scene(50, 50)
    s.push()
    assert s.depth == 2
    s.pop()
    with pytest.raises(ValueError, match="last matrix"):
        s.pop()


def test_unbalanced_pop_in_a_with_block_is_an_error() -> None:
    s = moviola.Scene(50, 50)
    with pytest.raises(ValueError, match="unbalanced"), s.push():
        s.push()


def test_an_error_inside_a_with_block_still_pops() -> None:
    s = moviola.Scene(50, 50)
    with pytest.raises(ZeroDivisionError), s.push():
        _ = 1 / 0
    assert s.depth == 1


def test_repr_png_is_the_image() -> None:
    s = moviola.Scene(40, 30, steps=12)
    s.sphere(20, 15, 0, 10)
    data = s._repr_png_()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    with Image.open(io.BytesIO(data)) as im:
        assert np.array_equal(np.asarray(im.convert("RGB")), s.image())


def test_save_writes_the_format_of_the_extension(tmp_path: Path) -> None:
    s = moviola.Scene(40, 30, steps=12)
    s.box(5, 25, 0, 20, 20, 20)
    assert s.save(tmp_path / "a").name == "a.png"
    path = s.save(tmp_path / "sub" / "b.ppm")
    assert path.read_bytes().startswith(b"P3")
    assert np.array_equal(ppm.read_ppm(path), s.image())


def test_image_follows_later_changes() -> None:
    s = moviola.Scene(40, 40, steps=12)
    s.sphere(20, 20, 0, 15)
    first = s.image()
    s.light("blue", color=(0, 0, 255))
    assert not np.array_equal(first, s.image()), "a new light changes the picture"
    s.image()[:] = 0  # callers get a copy, not the cache
    assert s.image().any()


@pytest.mark.parametrize(("call", "message"), [
    (lambda s: s.sphere(0, 0, 0, -1), "radius must be positive"),
    (lambda s: s.sphere(0, 0, "a", 1), "must be a number"),
    (lambda s: s.sphere(0, float("nan"), 0, 1), "finite"),
    (lambda s: s.box(0, 0, 0, 1, 0, 1), "height must be positive"),
    (lambda s: s.rotate("w", 10), "axis"),
    (lambda s: s.shading("goroud"), "unknown shading"),
    (lambda s: s.sphere(0, 0, 0, 1, material="nope"), "undefined material"),
    (lambda s: s.sphere(0, 0, 0, 1, coords="nowhere"), "undefined coordinate system"),
    (lambda s: s.light("l", direction=(0, 0, 0)), "needs a direction"),
    (lambda s: s.light("l", color=(300, 0, 0)), r"\[0, 255\]"),
    (lambda s: s.material("m", ka=(0.1, 0.2)), "three numbers"),
    (lambda s: s.mesh("missing.obj"), "not found"),
    (lambda s: s.mesh("model.txt"), "unsupported mesh"),
    (lambda s: s.camera((1, 2, 3), (1, 2, 3)), "same point"),
    (lambda s: s.move(True, 0, 0), "must be a number"),
])
def test_bad_arguments_raise_clear_value_errors(call: object, message: str) -> None:
    s = moviola.Scene(50, 50)
    with pytest.raises(ValueError, match=message):
        call(s)  # type: ignore[operator]
    assert s.program().ops == ()


@pytest.mark.parametrize("kwargs", [{"width": 0}, {"height": 2.5}, {"steps": 2},
                                    {"shading": "toon"}, {"width": 10**5, "height": 10**5}])
def test_bad_scene_settings(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        moviola.Scene(**kwargs)  # type: ignore[arg-type]


def test_camera_matches_mdl_camera() -> None:
    s = moviola.Scene(60, 60, steps=12)
    s.camera((30, 60, 120), (30, 30, 0))
    s.box(10, 50, 10, 40, 40, 40)
    script = "screen 60 60 camera 30 60 120 30 30 0 box 10 50 10 40 40 40"
    assert np.array_equal(s.image(), moviola.render_source(script, steps=12).image)


TRANSFORM = st.one_of(
    st.tuples(st.just("move"), st.integers(-20, 20), st.integers(-20, 20), st.integers(-20, 20)),
    st.tuples(st.just("scale"), st.sampled_from([0.5, 1, 1.5]), st.sampled_from([0.5, 1, 2]),
              st.just(1)),
    st.tuples(st.just("rotate"), st.sampled_from("xyz"), st.integers(-180, 180)),
    st.tuples(st.just("sphere"), st.integers(0, 64), st.integers(0, 64), st.integers(4, 30)),
    st.tuples(st.just("box"), st.integers(0, 64), st.integers(0, 64), st.integers(4, 30)),
    st.tuples(st.just("shading"), st.sampled_from(["flat", "gouraud", "phong", "wireframe"])),
    st.just(("push",)), st.just(("pop",)),
)


@settings(max_examples=15, deadline=None)
@given(st.lists(TRANSFORM, max_size=12))
def test_random_scenes_match_their_scripts(commands: list[tuple[object, ...]]) -> None:
    s = moviola.Scene(64, 64, steps=8)
    lines = ["screen 64 64"]
    for name, *args in commands:
        if name == "pop" and s.depth == 1:
            continue
        if name in ("sphere", "box"):
            x, y, size = args
            args = [x, y, 0, size] if name == "sphere" else [x, y, 0, size, size, size]
        getattr(s, name)(*args)
        lines.append(" ".join(str(a) for a in (name, *args)))
    expected = moviola.render_source("\n".join(lines), steps=8).image
    assert np.array_equal(s.image(), expected)


def test_light_directions_are_made_unit_as_mdl_makes_them() -> None:
    scene = moviola.Scene()
    for written in ("1e200 0 0", "1e-200 0 0", "3 4 0"):
        x, y, z = (float(v) for v in written.split())
        (mdl,) = moviola.compile_source(f"light l {written} 255 255 255").lights
        assert scene.light("l", (x, y, z)).direction == mdl.direction
    assert mdl.direction == (0.6, 0.8, 0.0)


def test_the_solids_are_the_registry_s() -> None:
    """How many numbers a solid takes is said once, by its geometry (``@solid``): ``solid``
    draws any registered one, and a named method, where there is one, takes as many numbers."""
    import inspect

    from moviola.geometry.solids import SOLIDS

    for kind, found in SOLIDS.items():
        scene = Scene(50, 50)
        scene.solid(kind, *[1.0] * found.count)
        (op,) = scene.program().ops
        assert isinstance(op, ops.Solid) and (op.kind, len(op.numbers)) == (kind, found.count)
        if hasattr(Scene, kind):
            named = [p for p in inspect.signature(getattr(Scene, kind)).parameters.values()
                     if p.kind is p.POSITIONAL_OR_KEYWORD][1:]
            assert len(named) == found.count, kind
    with pytest.raises(TypeError, match="sphere takes 4 numbers"):
        Scene().solid("sphere", 1, 2, 3)
    with pytest.raises(ValueError, match="unknown solid"):
        Scene().solid("tetra", 1, 2, 3, 4, 5)
