"""The ray tracer draws what the rasterizer draws where neither shadows nor mirrors are in
play (the same object at every pixel but within 1 px of a silhouette); pictures do not depend
on threads or workers; --aa samples the same pattern in both renderers."""

from __future__ import annotations

import numpy as np
import pytest

import moviola
from moviola.raytrace import build as scenes
from moviola.raytrace.tracer import trace
from moviola.render import camera, lighting
from moviola.render.canvas import Canvas
from raytrace.tracing import near

# Materials lit by the ambient light alone: each object is one colour, its label.
LABELS = """
screen 120 100
ambient 255 255 255
constants a 1 0 0 0 0 0 0 0 0
constants b 0 0 0 1 0 0 0 0 0
constants c 0 0 0 0 0 0 1 0 0
constants d 0.5 0 0 0.5 0 0 0 0 0
"""
SCENES = {
    "overlapping solids": """
        push move 60 50 0 rotate y 30 rotate x 20
        sphere a -20 0 0 30
        box b -10 25 20 40 50 40
        torus c 15 -5 10 8 25
        cone d 20 -40 -10 20 40
        pop""",
    "interpenetrating": """
        sphere a 50 50 0 30
        sphere b 70 50 10 30
        push move 60 50 0 rotate x 60 torus c 0 0 0 6 35 pop""",
    "perspective": """
        camera 0 80 300 60 50 0
        push move 60 50 0 rotate y 20
        box a -40 40 40 80 80 80
        sphere b 0 0 50 25
        pyramid c -30 40 -20 30 30
        pop""",
}


def _both(body: str, mode: str) -> tuple[np.ndarray, np.ndarray]:
    source = LABELS + f"shading {mode}\n" + body
    raster = moviola.render_source(source).image
    traced = moviola.render_source(source.replace(f"shading {mode}",
                                                  f"shading {mode}\nshading raytrace", 1)
                                   ).image
    return raster, traced


@pytest.mark.parametrize("name", list(SCENES))
@pytest.mark.parametrize("mode", ["flat", "phong"])
def test_the_same_object_at_every_pixel_but_at_silhouettes(name: str, mode: str) -> None:
    raster, traced = _both(SCENES[name], mode)
    assert len(np.unique(raster.reshape(-1, 3), axis=0)) >= 4  # several objects are seen
    labels = raster.reshape(-1, 3) @ np.array([1, 256, 65536])
    labels = labels.reshape(raster.shape[:2])
    edges = np.zeros_like(labels, dtype=bool)
    edges[:, 1:] |= labels[:, 1:] != labels[:, :-1]
    edges[1:, :] |= labels[1:, :] != labels[:-1, :]
    edges[:, :-1] |= edges[:, 1:].copy()
    edges[:-1, :] |= edges[1:, :].copy()
    differ = np.any(raster != traced, axis=-1)
    assert not np.any(differ & ~near(edges, 1)), differ.sum()


def _sphere_scene() -> scenes.TraceScene:
    from moviola.geometry import solids
    from moviola.program import ops

    builder = scenes.SceneBuilder()
    glass = ops.Material("g", (0.1,) * 3, (0.3,) * 3, (0.6,) * 3, 0.2, 0.6, 1.5, 30.0)
    floor = ops.Material("f", (0.2,) * 3, (0.7,) * 3, (0.1,) * 3)
    ball = solids.SOLIDS["sphere"].mesh((40.0, 45.0, 20.0, 25.0), 40)
    ground = solids.SOLIDS["box"].mesh((-10.0, 20.0, 0.0, 120.0, 10.0, 100.0), 40)
    builder.add(ball.vertices, ball.faces, glass, True)
    builder.add(ground.vertices, ground.faces, floor, False)
    return builder.build()


def test_threads_do_not_change_a_single_byte() -> None:
    scene = _sphere_scene()
    lights = lighting.scene_of([50] * 3, [[0.37, 0.56, 0.74]], [[255, 255, 255]])
    pictures = []
    for threads in (1, 2, 3):
        canvas = Canvas(90, 70)
        trace(canvas, camera.orthographic(90, 70), lights, scene, 2, 5, threads)
        pictures.append((canvas.color.tobytes(), canvas.zbuf.tobytes()))
    assert pictures[0] == pictures[1] == pictures[2]


def test_an_animation_is_the_same_on_one_worker_or_two() -> None:
    source = ("frames 4\nbasename spin\nvary k 0 3 0 1\nscreen 60 60\nshading raytrace\n"
              "constants m 0.1 0.2 0.3 0.1 0.2 0.3 0.1 0.2 0.3\nfinish m reflect 0.5\n"
              "push move 30 30 0 rotate y 90 k sphere m -10 0 0 12 box 5 10 10 10 20 20 pop")
    one = moviola.render_source(source, workers=1, aa=2).frames
    two = moviola.render_source(source, workers=2, aa=2).frames
    assert all(np.array_equal(a, b) for a, b in zip(one, two, strict=True))
    assert not np.array_equal(one[0], one[3])


@pytest.mark.parametrize("aa", [2, 3, 4])
def test_aa_samples_the_same_pattern_in_both_renderers(aa: int) -> None:
    source = LABELS + "shading flat\npolygon\n".replace("polygon\n", "") + (
        "push move 60 50 0 rotate z 17 box a -30 30 0 60 60 10 pop")
    raster = moviola.render_source(source, aa=aa).image
    traced = moviola.render_source(source.replace("shading flat", "shading raytrace"),
                                   aa=aa).image
    plain = moviola.render_source(source).image
    red = raster[..., 0].astype(int)
    assert len(np.unique(red)) > 2  # edge pixels are blends, not only 0 and 255
    assert len(np.unique(plain[..., 0])) == 2
    # Each pixel is the mean of the same N x N sub-pixel centres; the two renderers may
    # disagree at a sample that falls exactly on an edge, one sample's worth at most.
    assert np.abs(red - traced[..., 0].astype(int)).max() <= 255 // (aa * aa) + 1


def test_lines_are_drawn_over_the_traced_picture_through_its_depth() -> None:
    source = ("screen 60 60\nshading raytrace\nsphere 30 30 0 20\n"
              "line 0 10 100 60 10 100\nline 0 30 -100 60 30 -100")
    image = moviola.render_source(source).image
    assert np.all(image[60 - 1 - 10] == 255)  # the line in front of everything: white
    row = image[60 - 1 - 30]
    assert np.all(row[:8] == 255) and not np.any(np.all(row[15:45] == 255, axis=-1))
