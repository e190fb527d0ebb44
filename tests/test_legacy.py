"""Scripts of the earlier assignments (notes §5.1): one global matrix T and an edge/polygon list.

``move``, ``scale`` and ``rotate`` left-multiply T, ``apply`` transforms the list by T, ``ident``
resets T, ``clear`` empties the list, ``save`` and ``display`` draw the list on a fresh canvas.
And in a coordinate-stack script, ``clear`` wipes the canvas.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from moviola import engine
from moviola.compiler import CompileError, compile_source
from moviola.diagnostics import Severity
from moviola.geometry.textures import Skin
from moviola.interpreter import Interpreter
from moviola.program import Material, ops
from moviola.settings import RenderSettings
from naive import naive_matrix, naive_transform
from test_cli import run


class Recorder:
    """A renderer that keeps what it is asked to draw since its last ``clear``."""

    def __init__(self) -> None:
        self.edges: list[np.ndarray] = []
        self.meshes: list[np.ndarray] = []
        self.clears = 0

    def draw_mesh(self, vertices_world: np.ndarray, faces: np.ndarray, material: Material,
                  shading: ops.ShadingMode, skin: Skin | None = None) -> None:
        self.meshes.append(vertices_world.copy())

    def draw_edges(self, edges_world: np.ndarray, rgb: np.ndarray) -> None:
        self.edges.append(edges_world.copy())

    def snapshot(self) -> np.ndarray:
        return np.zeros((1, 1, 3), dtype=np.uint8)

    def clear(self) -> None:
        self.edges, self.meshes = [], []
        self.clears += 1


def listed(source: str) -> Recorder:
    """Run ``source``; the recorder holds the list as the script ends."""
    recorder = Recorder()
    Interpreter(recorder, steps=12).run(compile_source(source), {})
    return recorder


def edges_of(source: str) -> np.ndarray:
    return np.concatenate(listed(source).edges)


def pictures(source: str, tmp_path: Path) -> list[np.ndarray]:
    """The images of the script's ``save``s and ``display``s, in order."""
    settings = RenderSettings(output_dir=tmp_path, steps=12, quiet=True)
    frame = engine.render_frame(compile_source(source), 0, settings)
    return [request.image for request in frame.outputs]


def lit(image: np.ndarray) -> set[tuple[int, int]]:
    """World (x, y) of the pixels that are not black."""
    rows, cols = np.nonzero(image.any(axis=2))
    return {(int(c), image.shape[0] - 1 - int(r)) for r, c in zip(rows, cols, strict=True)}


def test_translate_scale_rotate_is_the_notes_r_s_t_e0() -> None:
    # E3 = R·S·T·E0: (10, 0) moves to (20, 0), doubles to (40, 0), turns to (0, 40).
    edges = edges_of("line 10 0 0 20 0 0  ident  move 10 0 0  scale 2 2 2  rotate z 90  apply")
    assert edges.tolist() == [[[0.0, 40.0, 0.0], [0.0, 60.0, 0.0]]]


ONCE = """screen 60 60
line 5 0 0 15 0 0
box 0 6 0 4 4 4
ident
move 5 3 0
scale 2 2 1
rotate z 30
apply
save once.png
"""
THREE_TIMES = """screen 60 60
line 5 0 0 15 0 0
box 0 6 0 4 4 4
ident  move 5 3 0    apply
ident  scale 2 2 1   apply
ident  rotate z 30   apply
save three.png
"""


def test_one_apply_of_three_transforms_equals_three_applies(tmp_path: Path) -> None:
    once, three = listed(ONCE), listed(THREE_TIMES)
    assert np.allclose(np.concatenate(once.edges), np.concatenate(three.edges))
    assert np.allclose(once.meshes[0], three.meshes[0])
    (image_once,) = pictures(ONCE, tmp_path)
    (image_three,) = pictures(THREE_TIMES, tmp_path)
    assert np.array_equal(image_once, image_three)
    assert len(lit(image_once)) > 50  # the line and the lit box


def test_apply_keeps_t_and_ident_resets_it() -> None:
    assert edges_of("line 0 0 0 1 0 0 ident move 10 0 0 apply apply")[0, 0].tolist() == [
        20.0, 0.0, 0.0]
    assert edges_of("line 0 0 0 1 0 0 move 100 0 0 ident move 5 0 0 apply")[0, 0].tolist() == [
        5.0, 0.0, 0.0]
    # T starts as the identity: apply before any transform changes nothing.
    assert edges_of("line 1 2 3 4 5 6 apply").tolist() == [[[1, 2, 3], [4, 5, 6]]]


def test_shapes_listed_after_apply_wait_for_the_next_apply() -> None:
    edges = edges_of("ident move 10 0 0 line 0 0 0 1 0 0 apply line 0 5 0 1 5 0")
    assert edges[:, 0].tolist() == [[10.0, 0.0, 0.0], [0.0, 5.0, 0.0]]


def test_clear_empties_the_list(tmp_path: Path) -> None:
    source = "screen 20 20 line 2 2 0 17 2 0 ident clear line 2 10 0 17 10 0 save a.png"
    assert edges_of(source).tolist() == [[[2, 10, 0], [17, 10, 0]]]
    (image,) = pictures(source, tmp_path)
    assert lit(image) == {(x, 10) for x in range(2, 18)}


def test_save_and_display_draw_the_list_as_it_is(tmp_path: Path) -> None:
    source = """screen 30 30
line 0 0 0 9 0 0
display
ident move 0 20 0 apply
save after.png
"""
    before, after = pictures(source, tmp_path)
    assert lit(before) == {(x, 0) for x in range(10)}
    assert lit(after) == {(x, 20) for x in range(10)}  # a fresh canvas: the old line is gone
    white = after[30 - 1 - 20, 0]
    assert white.tolist() == [255, 255, 255]


def test_listed_solids_are_filled_and_lit_as_a_stack_script_draws_them(tmp_path: Path) -> None:
    solids = "screen 80 80 shading gouraud sphere 40 40 0 20 box 5 75 -30 20 20 20 "
    (stack,) = pictures(solids + "save s.png", tmp_path)
    (legacy,) = pictures(solids + "ident apply save l.png", tmp_path)
    assert np.array_equal(stack, legacy)
    assert len(set(map(tuple, stack.reshape(-1, 3)))) > 20  # shaded, not flat white


def test_a_legacy_frame_ends_as_its_list() -> None:
    rendering_source = "screen 20 20 line 0 5 0 19 5 0 ident move 0 3 0 apply"
    program = compile_source(rendering_source)
    frame = engine.render_frame(program, 0, RenderSettings(steps=12, quiet=True))
    assert lit(frame.image) == {(x, 8) for x in range(20)}


def test_stack_script_clear_between_saves_starts_a_new_picture(tmp_path: Path) -> None:
    first, second = pictures("""screen 60 60
sphere 20 20 0 10
save first.png
clear
box 35 55 0 15 15 15
save second.png
""", tmp_path)
    (box_alone,) = pictures("screen 60 60 box 35 55 0 15 15 15 save b.png", tmp_path)
    assert not np.array_equal(first, second)
    assert (20, 20) in lit(first) and (20, 20) not in lit(second)
    assert np.array_equal(second, box_alone)  # no trace of the sphere, nor of its depths


def test_the_analyzer_decides_the_form() -> None:
    assert compile_source("ident line 0 0 0 1 1 1").legacy
    assert compile_source("line 0 0 0 1 1 1 apply").legacy
    assert not compile_source("line 0 0 0 1 1 1 clear push pop").legacy
    source = "push move 5 0 0 line 0 0 0 1 0 0 pop apply"
    program = compile_source(source)
    warnings = [w for w in program.warnings if w.severity is Severity.WARNING]
    assert [w.span.col for w in warnings if w.span] == [1, source.index("pop") + 1]
    assert all("no effect" in w.message and "ident/apply" in w.message for w in warnings)
    assert not any(isinstance(op, ops.Push | ops.Pop) for op in program.ops)


def test_stack_commands_have_no_effect_in_a_legacy_script() -> None:
    edges = edges_of("push move 5 0 0 save_coord_system cs line 0 0 0 cs 1 0 0 pop apply")
    assert edges.tolist() == [[[5, 0, 0], [6, 0, 0]]]  # move went to T; cs names nothing


def test_the_keywords_are_case_insensitive_and_reserved() -> None:
    assert compile_source("IDENT Apply CLEAR").ops == (ops.Ident(), ops.Apply(), ops.Clear())
    with pytest.raises(CompileError, match="command name"):
        compile_source("set clear 1")


TRANSFORM = st.one_of(
    st.tuples(st.just("move"), *[st.floats(-200, 200, allow_nan=False)] * 3),
    st.tuples(st.just("scale"), *[st.floats(-3, 3, allow_nan=False)] * 3),
    st.tuples(st.just("rotate"), st.sampled_from(["x", "y", "z"]),
              st.floats(-720, 720, allow_nan=False)),
)
POINT = st.tuples(*[st.floats(-300, 300, allow_nan=False)] * 3)


@given(st.lists(st.tuples(POINT, POINT), min_size=1, max_size=3),
       st.lists(TRANSFORM, max_size=6))
def test_transforms_act_in_the_order_written(lines: list[tuple[tuple[float, ...], ...]],
                                             transforms: list[tuple[float | str, ...]]) -> None:
    script = " ".join(f"line {' '.join(map(repr, a + b))}" for a, b in lines)
    script += " ident " + " ".join(" ".join(map(str, t)) for t in transforms) + " apply"
    expected = []
    for a, b in lines:
        ends = []
        for point in (a, b):
            p = list(point)
            for kind, *args in transforms:  # each matrix in turn, the first written first
                p = naive_transform(naive_matrix(str(kind), *args), p)
            ends.append(p)
        expected.append(ends)
    assert np.allclose(edges_of(script), expected, rtol=1e-9, atol=1e-6)


def test_cli_renders_a_script_file_without_an_extension(tmp_path: Path) -> None:
    # The course's format: each command on its own line, its arguments on the next.
    (tmp_path / "script").write_text("""line
0 0 0 40 0 0
ident
rotate
z 90
move
20 10 0
apply
save
pic.png
""")
    out = run("render", "script", "-o", "out", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    from PIL import Image

    with Image.open(tmp_path / "out" / "pic.png") as im:
        image = np.asarray(im.convert("RGB"))
    # Turned first, (0, 0..40), then moved: x = 20, y from 10 to 50. (Moved first and then
    # turned, it would lie at x = -10, off the canvas.)
    assert lit(image) == {(20, y) for y in range(10, 51)}


def test_animation_of_a_legacy_script_restarts_each_frame(tmp_path: Path) -> None:
    source = "screen 20 20 frames 3 basename l vary k 0 2 0 2 line 0 0 0 5 0 0 ident " \
             "move 0 5 0 k apply"
    program = compile_source(source)
    settings = RenderSettings(output_dir=tmp_path, steps=12, quiet=True)
    rows = [sorted({y for _, y in lit(engine.render_frame(program, i, settings).image)})
            for i in range(3)]
    assert rows == [[0], [5], [10]]
