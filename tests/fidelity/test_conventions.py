"""Scripts that stress the course's conventions in new combinations, judged by derived facts.

Each scene below is also a script in ``tests/fidelity/scripts/`` (rewrite them with
``MOVIOLA_UPDATE_GOLDEN=1``), so the course engine can be run on them too. Nothing here is a
stored picture: from the scene's geometry, transformed as MDL.md says (``scenes``, rotations
from ``naive.naive_rotate``), the checks (``checks``) derive what must be seen: the flat colour
of each visible face of a box, the extent of every shape, where a torus's hole shows, where a
sphere's highlight sits, which pole of a wireframe sphere faces the viewer.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np
import pytest

import moviola
from fidelity import checks
from fidelity.scenes import Box, Frame, Op, Scene, Sphere, Torus, script

SCRIPTS = Path(__file__).resolve().parent / "scripts"

TEAL = ((0.1, 0.3, 0.2), (0.2, 0.6, 0.4), (0.2, 0.7, 0.3))  # r, g, b: ka, kd, ks
MATTE = ((0.2, 0.4, 0.3),) * 3  # never saturates, so the highlight has one brightest spot


def rot(axis: str, degrees: float) -> Op:
    return ("rotate", axis, degrees)


def move(x: float, y: float, z: float = 0) -> Op:
    return ("move", x, y, z)


def scale(x: float, y: float, z: float) -> Op:
    return ("scale", x, y, z)


BOX_TURNS = Scene(
    "box_turns", "boxes turned about every axis, nested inside a parent turned about z",
    (Frame((move(250, 250), rot("z", 15)), children=(
        Frame((move(-140, 130), rot("y", 40), rot("x", 25)),
              (Box((-50, 35, 25), (100, 70, 50), "teal"),)),
        Frame((move(140, 130), rot("y", -40), rot("x", -25)), (Box((-45, 45, 30), (90, 90, 60)),)),
        Frame((move(-140, -130), rot("x", 60), rot("z", 30), rot("y", 20)),
              (Box((-40, 50, 30), (80, 100, 60), "teal"),)),
        Frame((move(125, -130), scale(1.4, 0.6, 1), rot("y", 35), rot("x", 20)),
              (Box((-40, 40, 40), (80, 80, 80)),)),
        Frame((rot("x", -35),), children=(
            Frame((rot("y", 65),), children=(
                Frame((rot("z", 25),), (Box((-30, 25, 20), (60, 50, 40), "teal"),)),)),)),
    )),),
    {"teal": TEAL},
)


def _facing(face: str) -> tuple[Op, ...]:
    """The turn that brings ``face`` of a box to face the viewer (+z)."""
    return {"front": (), "back": (rot("y", 180),), "left": (rot("y", 90),),
            "right": (rot("y", -90),), "top": (rot("x", 90),), "bottom": (rot("x", -90),)}[face]


FACES = ("front", "back", "left", "right", "top", "bottom")
BOX_FACES = Scene(
    "box_faces", "a 90x60x30 box turned so each face in turn faces the viewer, then tilted",
    tuple(Frame((move(95 + 155 * (i % 3), 360 - 220 * (i // 3)), rot("x", 20), rot("y", -25),
                 *_facing(face)), (Box((-45, 30, 15), (90, 60, 30), "teal"),))
          for i, face in enumerate(FACES)),
    {"teal": TEAL},
)

SPHERE_TURNS = Scene(
    "sphere_turns", "spheres turned every way keep their highlight where the light puts it",
    tuple(Frame((move(90 + 160 * (i % 3), 340 - 180 * (i // 3)), *turn), (shape,))
          for i, (turn, shape) in enumerate([
              ((), Sphere((0, 0, 0), 70, "matte")),
              ((rot("y", 90),), Sphere((0, 0, 0), 70, "matte")),
              ((rot("x", 45), rot("y", 45)), Sphere((0, 0, 0), 70, "matte")),
              ((rot("z", 70),), Sphere((0, 0, 0), 70, "matte")),
              ((rot("x", -60), rot("y", 120), rot("z", 33)), Sphere((10, -5, 8), 60, "matte")),
              ((scale(1.1, 0.55, 1), rot("z", 30)), Sphere((0, 0, 0), 65, "matte")),
          ])),
    {"matte": MATTE},
)

SPHERE_POLES = Scene(
    "sphere_poles", "wireframe spheres: the pole (x +- R) that a turn brings to the front",
    (Frame((move(130, 370), rot("y", 60)), (Sphere((0, 0, 0), 105),)),
     Frame((move(370, 370), rot("y", -60)), (Sphere((0, 0, 0), 105),)),
     Frame((move(130, 130), rot("z", 40), rot("y", 50)), (Sphere((0, 0, 0), 105),)),
     Frame((move(370, 130), rot("x", 35)), children=(
         Frame((rot("y", -65),), (Sphere((0, 0, 0), 105),)),))),
    shading="wireframe",
)

TORUS_TURNS = Scene(
    "torus_turns", "tori turned every way: the hole shows exactly when R |axis z| > r",
    tuple(Frame((move(*at), *turn), (shape,)) for at, turn, shape in [
        ((85, 415), (rot("x", 90),), Torus((0, 0, 0), 14, 50)),
        ((250, 415), (rot("x", 60), rot("y", 30)), Torus((0, 0, 0), 14, 50)),
        ((415, 415), (rot("y", 80),), Torus((0, 0, 0), 14, 50)),
        ((85, 250), (rot("z", 60), rot("x", 30)), Torus((0, 0, 0), 14, 50)),
        ((250, 250), (rot("y", 45), rot("x", -50)), Torus((20, 0, 10), 14, 45)),
        ((415, 250), (rot("z", 90), rot("x", 8)), Torus((0, 0, 0), 14, 50)),
        ((85, 85), (rot("x", 70), rot("z", -40), rot("y", 30)), Torus((0, 5, 0), 14, 50)),
        ((330, 85), (scale(1.6, 0.8, 1), rot("z", 30), rot("x", 75)), Torus((0, 0, 0), 14, 50)),
    ]),
)

SCENES = [BOX_TURNS, BOX_FACES, SPHERE_TURNS, SPHERE_POLES, TORUS_TURNS]


def _render(scene: Scene) -> np.ndarray:
    result = moviola.render_source(script(scene), filename=f"{scene.name}.mdl")
    assert not result.warnings, [w.message for w in result.warnings]
    image: np.ndarray = result.image
    return image


@pytest.fixture(scope="module")
def pictures() -> dict[str, np.ndarray]:
    return {scene.name: _render(scene) for scene in SCENES}


@pytest.mark.parametrize("scene", SCENES, ids=[s.name for s in SCENES])
def test_script_file_is_the_scene(scene: Scene) -> None:
    path = SCRIPTS / f"{scene.name}.mdl"
    if os.environ.get("MOVIOLA_UPDATE_GOLDEN"):
        SCRIPTS.mkdir(exist_ok=True)
        path.write_text(script(scene))
    assert path.read_text() == script(scene), f"rewrite {path} with MOVIOLA_UPDATE_GOLDEN=1"


@pytest.mark.parametrize("scene", SCENES, ids=[s.name for s in SCENES])
def test_every_shape_spans_its_transformed_extent(
    scene: Scene, pictures: dict[str, np.ndarray]
) -> None:
    assert not checks.layout_problems(scene)
    assert not checks.extent_problems(scene, pictures[scene.name])


@pytest.mark.parametrize("scene", [BOX_TURNS, BOX_FACES], ids=["box_turns", "box_faces"])
def test_boxes_show_the_faces_their_turns_bring_forward(
    scene: Scene, pictures: dict[str, np.ndarray]
) -> None:
    assert not checks.box_face_problems(scene, pictures[scene.name], min_faces=2)


def test_each_box_shows_the_face_its_turn_brings_forward(pictures: dict[str, np.ndarray]) -> None:
    for frame, face in zip(BOX_FACES.frames, FACES, strict=True):
        (box,) = frame.shapes
        assert isinstance(box, Box)
        judged, problems = checks.judge_box(box, frame.ops, pictures["box_faces"], TEAL)
        assert face in judged and not problems, (face, judged, problems)


def test_sphere_highlights_stay_with_the_light(pictures: dict[str, np.ndarray]) -> None:
    normal, _ = checks.brightest_normal(MATTE)
    assert normal[0] > 0 and normal[1] > 0  # up and to the right, towards (0.5, 0.75, 1)
    assert not checks.highlight_problems(SPHERE_TURNS, pictures["sphere_turns"], MATTE)


def test_wireframe_spheres_show_the_pole_their_turn_brings_forward(
    pictures: dict[str, np.ndarray]
) -> None:
    assert not checks.pole_problems(SPHERE_POLES, pictures["sphere_poles"])


def test_tori_show_their_holes_where_their_axes_face_the_viewer(
    pictures: dict[str, np.ndarray]
) -> None:
    seen_through = [margin > 0 for _, _, margin in checks.holes(TORUS_TURNS)]
    assert seen_through.count(True) >= 3 and seen_through.count(False) >= 2
    assert not checks.hole_problems(TORUS_TURNS, pictures["torus_turns"])


def _y_the_other_way(frame: Frame) -> Frame:
    ops = tuple(("rotate", "y", -float(op[2])) if op[:2] == ("rotate", "y") else op
                for op in frame.ops)
    return Frame(ops, frame.shapes, tuple(_y_the_other_way(c) for c in frame.children))


@pytest.mark.parametrize("scene", [BOX_TURNS, BOX_FACES, SPHERE_POLES, TORUS_TURNS],
                         ids=["box_turns", "box_faces", "sphere_poles", "torus_turns"])
def test_the_checks_catch_rotate_y_turning_the_wrong_way(scene: Scene) -> None:
    # Draw each scene with every y angle negated (what Moviola drew before it followed the
    # course's engines), then judge it as the scene as written: the checks must object.
    wrong = _render(dataclasses.replace(scene, frames=tuple(map(_y_the_other_way, scene.frames))))
    found = (checks.box_face_problems(scene, wrong) + checks.pole_problems(scene, wrong)
             + checks.hole_problems(scene, wrong) + checks.extent_problems(scene, wrong))
    assert found
