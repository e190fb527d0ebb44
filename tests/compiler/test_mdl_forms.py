"""Every command of MDL.md parses in every argument form, into the node that form means."""

from __future__ import annotations

import pytest

from moviola.compiler import nodes
from moviola.compiler.commands import COMMANDS
from moviola.compiler.parser import format_tokens, parse_all, tokenize


def parse(text: str) -> nodes.Script:
    """The script of ``text``, which has no syntax error."""
    parsed = parse_all(text)
    assert not any(d.is_error for d in parsed.diagnostics), parsed.diagnostics
    return parsed.script


FORMS: list[tuple[str, type]] = [
    ("push", nodes.Push), ("pop", nodes.Pop),
    ("move 1 -2 +3.5", nodes.Move), ("move .5 4. 1e-3 k", nodes.Move),
    ("scale 1 2 3", nodes.Scale), ("scale 1 2 3 k", nodes.Scale),
    ("rotate x 30", nodes.Rotate), ("rotate Y -45 k", nodes.Rotate),
    ("save_coord_system cs", nodes.SaveCoordSystem),
    ("sphere 1 2 3 4", nodes.Shape), ("sphere c 1 2 3 4", nodes.Shape),
    ("sphere 1 2 3 4 cs", nodes.Shape), ("sphere c 1 2 3 4 cs", nodes.Shape),
    ("torus 1 2 3 4 5", nodes.Shape), ("torus c 1 2 3 4 5 cs", nodes.Shape),
    ("box 1 2 3 4 5 6", nodes.Shape), ("box c 1 2 3 4 5 6 cs", nodes.Shape),
    ("cylinder 1 2 3 4 5", nodes.Shape), ("cylinder c 1 2 3 4 5 cs", nodes.Shape),
    ("cone 1 2 3 4 5", nodes.Shape), ("cone c 1 2 3 4 5 cs", nodes.Shape),
    ("pyramid 1 2 3 4 5", nodes.Shape), ("pyramid c 1 2 3 4 5 cs", nodes.Shape),
    ("line 1 2 3 4 5 6", nodes.Line), ("line c 1 2 3 4 5 6", nodes.Line),
    ("line 1 2 3 a 4 5 6", nodes.Line), ("line 1 2 3 4 5 6 b", nodes.Line),
    ("line c 1 2 3 a 4 5 6 b", nodes.Line),
    ("mesh :teapot", nodes.Mesh), ("mesh : ../m/teapot.obj", nodes.Mesh),
    ("mesh c :cube.stl", nodes.Mesh), ("mesh shiny :cube.stl cs", nodes.Mesh),
    ("mesh teapot.obj", nodes.Mesh), ("mesh ../m/teapot.obj cs", nodes.Mesh),
    ("circle 1 2 3 4", nodes.Circle), ("hermite 1 2 3 4 5 6 7 8", nodes.Hermite),
    ("bezier 1 2 3 4 5 6 7 8", nodes.Bezier), ("qbezier 1 2 3 4 5 6", nodes.QBezier),
    ("light 255 255 255 0.5 0.75 1", nodes.Light), ("light l 0.5 0.75 1 255 0 0", nodes.Light),
    ("ambient 50 50 50", nodes.Ambient),
    ("constants c 1 2 3 4 5 6 7 8 9", nodes.Constants),
    ("constants c 1 2 3 4 5 6 7 8 9 10 11 12", nodes.Constants),
    ("finish c", nodes.Finish), ("finish c reflect .5", nodes.Finish),
    ("finish c transmit 0.9 ior 1.33 shine 20", nodes.Finish),
    *((f"shading {m}", nodes.Shading)
      for m in ("wireframe", "flat", "gouraud", "goroud", "phong", "raytrace")),
    ("frames 10", nodes.Frames), ("basename out/anim", nodes.Basename),
    ("vary k 0 9 0 1", nodes.Vary),
    *((f"vary k 0 9 0 1 {e}", nodes.Vary)
      for e in ("linear", "ease_in", "ease_out", "ease_in_out", "sine_in_out", "bounce")),
    ("set k 3", nodes.SetKnob), ("setknobs 1", nodes.SetKnobs),
    ("save_knobs pose", nodes.SaveKnobs), ("tween 0 9 a b", nodes.Tween),
    ("save out/face.png", nodes.Save), ("save face", nodes.Save), ("display", nodes.Display),
    ("screen 640 480", nodes.Screen), ("camera 0 0 500 0 0 0", nodes.Camera),
    ("focal 300", nodes.Focal), ("generate_rayfiles", nodes.Rayfiles), ("web", nodes.NoEffect),
    ("texture wall.png 0 0 0 1 0 0 1 1 0 0 1 0", nodes.Texture),
    ("ident", nodes.Ident), ("apply", nodes.Apply), ("clear", nodes.Clear),
]


@pytest.mark.parametrize(("source", "kind"), FORMS, ids=[f[0] for f in FORMS])
def test_form_parses(source: str, kind: type) -> None:
    for text in (source, source.upper().replace("MESH :", "mesh :"), f"push {source} pop"):
        commands = parse(text).commands
        assert any(isinstance(c, kind) for c in commands), text


def test_every_command_has_a_form() -> None:
    written = {f[0].split()[0] for f in FORMS}
    assert written == set(COMMANDS)


def test_optional_parts_land_in_the_right_fields() -> None:
    (line,) = parse("line c 1 2 3 a 4 5 6 b").commands
    assert isinstance(line, nodes.Line)
    assert line.material is not None and line.material.text == "c"
    assert line.start == (1, 2, 3) and line.end == (4, 5, 6)
    assert line.start_coords and line.start_coords.text == "a"
    assert line.end_coords and line.end_coords.text == "b"
    (mesh,) = parse("mesh shiny :cube.stl cs").commands
    assert isinstance(mesh, nodes.Mesh) and mesh.path == "cube.stl"
    assert mesh.coords is not None and mesh.coords.text == "cs"
    (c,) = parse("constants c 1 2 3 4 5 6 7 8 9 10 11 12").commands
    assert isinstance(c, nodes.Constants) and c.extra == (10, 11, 12)


def test_numbers_in_every_spelling() -> None:
    (move,) = parse("move -3 4. .5").commands
    assert isinstance(move, nodes.Move) and move.offset == (-3.0, 4.0, 0.5)
    (scale,) = parse("scale +2 1e-3 0.25").commands
    assert isinstance(scale, nodes.Scale) and scale.factors == (2.0, 0.001, 0.25)


def test_file_names_keep_slashes_and_keywords() -> None:
    (save,) = parse("save out/push.png").commands
    assert isinstance(save, nodes.Save) and save.path == "out/push.png"


def test_names_with_dots_and_knob_x() -> None:
    cmds = parse("constants .white 1 1 1 1 1 1 1 1 1 sphere .white 1 2 3 4 move 1 0 0 x").commands
    assert isinstance(cmds[1], nodes.Shape) and cmds[1].material is not None
    assert cmds[1].material.text == ".white"
    assert isinstance(cmds[2], nodes.Move) and cmds[2].knob is not None
    assert cmds[2].knob.text == "x"


def test_tokens_listing() -> None:
    listing = format_tokens(tokenize("push\nmesh shiny :a/b.obj // c\nsave x.png"))
    assert listing.splitlines() == [
        "1:1  PUSH  'push'", "2:1  MESH  'mesh'", "2:6  MESH_WORD  'shiny'", "2:12  COLON  ':'",
        "2:13  FILENAME  'a/b.obj'", "3:1  SAVE  'save'", "3:6  FILENAME  'x.png'"]
