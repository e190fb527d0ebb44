"""Pipeline views on scenes whose depth, normals and culled faces are known analytically."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import moviola
from moviola import engine
from moviola.compiler import compile_source
from moviola.render import views
from moviola.settings import VIEWS, RenderSettings
from naive import naive_rotate

R = 40
SPHERE = f"screen 101 101\nshading {{mode}}\nsphere 50 50 0 {R}\n"


def _view(source: str, view: str | None, **options: object) -> np.ndarray:
    return moviola.render_source(source, view=view, **options).image


def _world(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Column and world row (y up) of every pixel of ``image``."""
    h, w = image.shape[:2]
    jj, ii = np.mgrid[0:h, 0:w]
    return ii, (h - 1 - jj)


def test_the_views_are_the_ones_settings_names() -> None:
    assert tuple(views.VIEW_CLASSES) == VIEWS


def test_an_unknown_view_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown view 'dpeth'; use one of depth, normals"):
        RenderSettings(view="dpeth")


def test_a_spheres_depth_peaks_at_its_centre_and_follows_its_surface() -> None:
    image = _view(SPHERE.format(mode="flat"), "depth")
    grey = image[..., 0].astype(np.float64)
    assert (image[..., 0] == image[..., 1]).all() and (image[..., 1] == image[..., 2]).all()
    x, y = _world(image)
    r2 = (x - 50.0) ** 2 + (y - 50.0) ** 2
    drawn = grey > 0
    assert not drawn[r2 > (R + 1) ** 2].any() and drawn[r2 < (R - 1) ** 2].all()
    row, col = np.unravel_index(np.argmax(grey), grey.shape)
    assert abs(col - 50) <= 1 and abs((100 - row) - 50) <= 1 and grey.max() == 255
    assert grey[drawn].min() == views.FAR_GREY
    # Grey is linear in the sphere's z = sqrt(R² - r²): fit and look at the residuals.
    inside = r2 < (R - 1) ** 2
    z = np.sqrt(R * R - r2[inside])
    slope, offset = np.polyfit(z, grey[inside], 1)
    assert slope > 0
    assert np.abs(grey[inside] - (slope * z + offset)).max() < 4


def test_nearer_is_brighter_through_a_camera() -> None:
    source = ("camera 0 0 300 0 0 0\nsphere -60 0 0 30\nsphere 60 0 -200 30\n")
    grey = _view(source, "depth")[..., 0]
    near = grey[250 - 20:250 + 20, 190 - 20:190 + 20]  # in the sphere 270 to 330 from the eye
    far = grey[250 - 12:250 + 12, 286 - 12:286 + 12]  # in the one 470 to 530 away
    assert near.min() > far.max() > 0 and grey.max() == near.max() == 255


def _angles(image: np.ndarray, keep: float) -> np.ndarray:
    """Degrees between the decoded normal of each pixel within ``keep`` R of the centre and
    the sphere's own normal there."""
    x, y = _world(image)
    dx, dy = x - 50.0, y - 50.0
    inside = dx * dx + dy * dy < (keep * R) ** 2
    truth = np.stack([dx, dy, np.sqrt(np.maximum(R * R - dx * dx - dy * dy, 0))], axis=-1) / R
    decoded = views.decode_normals(image)
    decoded /= np.linalg.norm(decoded, axis=-1, keepdims=True)
    cos = np.clip((decoded * truth).sum(axis=-1), -1, 1)
    return np.degrees(np.arccos(cos[inside]))


@pytest.mark.parametrize(("mode", "worst"), [("flat", 4.0), ("gouraud", 1.5), ("phong", 1.5)])
def test_a_spheres_normals_follow_its_surface(mode: str, worst: float) -> None:
    image = _view(SPHERE.format(mode=mode), "normals")
    assert _angles(image, 0.9).max() < worst
    assert np.median(_angles(image, 0.9)) < worst / 2


def _box_normals() -> list[tuple[float, float, float]]:
    """The box's six face normals after ``rotate x 30`` then ``rotate y 40`` (MDL: the later
    transform acts first on the shape), computed with the notes' formulas."""
    out = []
    for n in [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]:
        out.append(naive_rotate("x", 30, naive_rotate("y", 40, n)))
    return out


BOX = """screen 200 200
push
move 100 100 0
rotate x 30
rotate y 40
{extra}box -40 40 40 80 80 80
pop
"""


def test_a_box_shows_exactly_its_three_front_faces() -> None:
    image = _view(BOX.format(extra=""), "normals")
    drawn = image.any(axis=-1)
    colours = np.unique(image[drawn], axis=0)
    front = [n for n in _box_normals() if n[2] > 0]
    assert len(front) == 3 and len(colours) == 3
    decoded = views.decode_normals(colours)
    for n in front:  # each front face's normal is one of the colours, to 1/127.5
        assert np.abs(decoded - np.array(n)).max(axis=1).min() <= 1 / 127.5 + 1e-9


def test_the_culling_view_shows_no_culled_face_of_a_closed_box() -> None:
    program = compile_source(BOX.format(extra=""))
    frame = engine.render_frame(program, 0, RenderSettings(view="culling"))
    assert not (frame.image == views.CULLED_RGB).all(axis=-1).any()
    assert frame.stats is not None and (frame.stats.drawn, frame.stats.culled) == (6, 6)
    plain = _view(BOX.format(extra=""), None)
    assert np.array_equal(frame.image, plain)  # the back faces are all behind the front ones


def test_a_mirrored_box_is_seen_from_inside_and_its_culled_faces_cover_it() -> None:
    mirrored = BOX.format(extra="scale -1 1 1\n")  # every triangle's winding is turned
    plain = _view(mirrored, None)
    culling = _view(mirrored, "culling")
    silhouette = _view(BOX.format(extra=""), None).any(axis=-1)
    magenta = (culling == views.CULLED_RGB).all(axis=-1)
    assert plain.any(axis=-1).sum() == silhouette.sum()  # its far faces, seen from inside
    assert not np.array_equal(plain, _view(BOX.format(extra=""), None))
    assert magenta.sum() == silhouette.sum() and (magenta == culling.any(axis=-1)).all()


EDGES = """screen 100 100
box 10 90 0 80 80 10
box 40 60 -50 20 20 10
"""


def test_edges_show_on_the_front_face_and_not_through_it() -> None:
    image = _view(EDGES, "edges")
    plain = _view(EDGES, None)
    edge = (image == views.EDGE_RGB).all(axis=-1)
    x, y = _world(image)
    on_border = ((np.abs(x - 10) <= 1) | (np.abs(x - 90) <= 1)) & (y >= 9) & (y <= 91) | (
        (np.abs(y - 10) <= 1) | (np.abs(y - 90) <= 1)) & (x >= 9) & (x <= 91)
    diagonal = (np.abs(x - y) <= 1) | (np.abs(x + y - 100) <= 1)
    assert not (edge & ~(on_border | diagonal)).any()  # the hidden box's edges do not show
    for side in (x == 10, y == 90):  # the square's border is drawn
        assert edge[side & (x >= 10) & (x <= 90) & (y >= 10) & (y <= 90)].mean() > 0.95
    assert (edge & diagonal & ~on_border).sum() >= 75  # and one diagonal of its two triangles
    assert np.array_equal(image[~edge], plain[~edge])


LINES = """screen 300 300
box 60 240 0 80 80 10
sphere 200 150 0 40
line 20 40 0 280 40 0
"""


def test_each_command_draws_in_the_colour_of_its_line() -> None:
    image = _view(LINES, "lines")
    for k, (x, y) in enumerate([(100, 200), (200, 150), (150, 40)]):
        assert tuple(image[299 - y, x]) == views.line_color(k), k
    for k in range(3):  # the legend's swatches, away from the shapes
        shown = (image == views.line_color(k)).all(axis=-1)
        assert shown[:, :20].any() or shown[:, 280:].any() or shown[:30].any()


def test_commands_on_one_line_share_its_colour_and_background_stays() -> None:
    image = _view("screen 300 300\nbox 20 100 0 50 50 5 box 200 100 0 50 50 5\n", "lines",
                  background=(10, 20, 30))
    assert tuple(image[299 - 75, 45]) == tuple(image[299 - 75, 225]) == views.line_color(0)
    assert tuple(image[299 - 280, 150]) == (10, 20, 30)


def test_a_legacy_scripts_list_is_coloured_by_the_lines_that_listed_it() -> None:
    source = "screen 300 300\nident\nbox 20 280 0 50 50 5\nsphere 200 150 0 40\napply\n"
    image = _view(source, "lines")
    assert tuple(image[299 - 255, 45]) == views.line_color(0)
    assert tuple(image[299 - 150, 200]) == views.line_color(1)


@given(st.lists(st.integers(0, 2**24 - 1), min_size=1, max_size=50))
def test_ids_survive_their_colours(ids: list[int]) -> None:
    assert views.decode_ids(views.encode_ids(np.array(ids))).tolist() == ids


def test_a_view_of_an_animation_is_not_taken_for_its_picture(tmp_path: Path) -> None:
    source = "frames 3 basename v\nvary k 0 2 0 1\nmove 0 0 0 k\nsphere 250 250 0 100\n"
    first = np.array(moviola.render_source(source, tmp_path).frames[0])
    again = moviola.render_source(source, tmp_path, view="depth")
    assert again.reused == [] and len(again.frames) == 3
    assert not np.array_equal(first, again.frames[0])
    assert (again.frames[0][..., 0] == again.frames[0][..., 2]).all()  # grey: the depth


def test_a_ray_traced_frame_is_viewed_as_the_triangles_it_traces() -> None:
    traced = "screen 101 101\nshading raytrace\nsphere 50 50 0 40\n"
    depth = _view(traced, "depth")
    assert depth[50, 50, 0] == 255 and depth[0, 0, 0] == 0


def test_a_save_in_a_view_saves_the_view(tmp_path: Path) -> None:
    moviola.render_source(SPHERE.format(mode="phong") + "save s.png\n", tmp_path,
                          view="normals")
    from PIL import Image

    saved = np.asarray(Image.open(tmp_path / "s.png").convert("RGB"))
    assert _angles(saved, 0.9).max() < 1.5


def test_normal_colours_round_trip() -> None:
    n = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.6, 0.0, 0.8]])
    rgb = np.floor(views.encode_normals(n)).astype(np.uint8)
    assert np.abs(views.decode_normals(rgb) - n).max() <= 1 / 127.5
    assert math.isclose(float(np.linalg.norm(views.face_normals(
        np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))[0])), 1.0)


def test_a_view_says_it_is_not_anti_aliased() -> None:
    rendering = moviola.render_source(SPHERE.format(mode="flat"), view="edges", aa=2)
    assert [w.message for w in rendering.warnings] == [
        "--view edges is drawn at one sample a pixel: --aa 2 is not applied to it"]
    assert rendering.image.shape == (101, 101, 3)
