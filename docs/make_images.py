"""Render every picture in the docs from the scripts printed in the docs.

Input: ``docs/*.md``. An ```` ```mdl ```` block followed by an image line
``![...](images/NAME.png)`` is the script of that picture (a ```` ```python ```` block followed
by one must leave its picture in a variable ``scene``, a ``moviola.Scene``); several images
after one block are all its pictures: ``NAME_view_V.png`` in the pipeline view V,
``NAME_steps.png`` its build-up (``moviola steps``), a name in ``DIFFS`` its differences from
a reference picture (``moviola diff``). The README's two hero images come from
``examples/04_lighting.mdl``, ``examples/06_robot.mdl`` and ``examples/10_raytrace.mdl``
(this one with ``--aa 2``).
Knows: how the docs keep their pictures small — the scripts set 250×250 canvases themselves,
solids are tessellated with 40 steps, PNGs are written with full compression, and an animated
script becomes an animated PNG (APNG).
Output: ``docs/images/*.png``. Run it from anywhere: ``python docs/make_images.py``.
"""

from __future__ import annotations

import contextlib
import io
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

import moviola

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
IMAGES = DOCS / "images"
STEPS = 40
HEROES = ("04_lighting", "06_robot", "10_raytrace")
AA = {"10_raytrace": 2}  # examples shown anti-aliased (--aa)
BLOCK = re.compile(r"^```(mdl|python)\n(.*?)^```\n", re.DOTALL | re.MULTILINE)
IMAGE = re.compile(r"\s*!\[[^\]]*\]\((images/[\w.-]+\.png)\)")
VIEW = re.compile(r"_view_(\w+)\.png$")
STEPS_FPS = 1.0
# Pictures of differences (moviola diff): the script's render against this reference.
DIFFS = {"images/tut_16_diff.png": ROOT / "tests" / "fidelity" / "reference" / "arm.course.png"}


def pictures(markdown: str) -> list[tuple[str, str, str]]:
    """``(language, code, image path relative to docs/)`` for every picture of every block."""
    found = []
    for block in BLOCK.finditer(markdown):
        at = block.end()
        while image := IMAGE.match(markdown, at):
            found.append((block.group(1), block.group(2), image.group(1)))
            at = image.end()
    return found


def png_bytes(frames: list[np.ndarray], fps: float) -> bytes:
    """A small PNG of one frame, or an APNG of several."""
    pils = [Image.fromarray(f, "RGB") for f in frames]
    buf = io.BytesIO()
    if len(pils) == 1:
        pils[0].save(buf, "PNG", optimize=True)
    else:
        pils[0].save(buf, "PNG", save_all=True, append_images=pils[1:],
                     duration=round(1000 / fps), loop=0, compress_level=9)
    return buf.getvalue()


def render_script(script: str, name: str, image: str) -> bytes:
    # The scripts run from the repository root, as the docs tell readers to (mesh paths).
    program = moviola.compile_source(script, name, cwd=ROOT)
    if image.endswith("_steps.png"):
        from moviola.settings import RenderSettings
        from moviola.teach.steps import build_up

        settings = RenderSettings(steps=STEPS, write_files=False)
        return png_bytes(list(build_up(program, settings, {}, 0, script)), STEPS_FPS)
    view = VIEW.search(image)
    rendering = moviola.render_program(program, steps=STEPS, workers=1,
                                       view=view.group(1) if view else None)
    if image in DIFFS:
        from moviola.teach.diff import difference_picture, read_picture

        return png_bytes([difference_picture(rendering.image, read_picture(DIFFS[image]))],
                         rendering.fps)
    return png_bytes(rendering.frames, rendering.fps)


def run_python(code: str, name: str) -> bytes:
    """Run a Python example in a scratch folder; its ``scene`` is the picture."""
    namespace: dict[str, object] = {}
    with tempfile.TemporaryDirectory() as scratch, contextlib.chdir(scratch):
        exec(compile(code, name, "exec"), namespace)
    scene = namespace["scene"]
    assert isinstance(scene, moviola.Scene), f"{name}: the example must define 'scene'"
    return png_bytes([scene.image()], 50.0)


def main() -> int:
    IMAGES.mkdir(exist_ok=True)
    for md in sorted(DOCS.glob("*.md")):
        for language, code, image in pictures(md.read_text(encoding="utf-8")):
            name = f"{md.name}:{image}"
            data = (render_script(code, name, image) if language == "mdl"
                    else run_python(code, name))
            (DOCS / image).write_bytes(data)
            print(f"{DOCS / image}: {len(data) // 1024} KiB")
    for hero in HEROES:
        rendering = moviola.render_file(ROOT / "examples" / f"{hero}.mdl", workers=1,
                                        aa=AA.get(hero, 1))
        (IMAGES / f"{hero}.png").write_bytes(png_bytes(rendering.frames, rendering.fps))
    total = sum(p.stat().st_size for p in IMAGES.glob("*.png"))
    print(f"docs/images: {total // 1024} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
