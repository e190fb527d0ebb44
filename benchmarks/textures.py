"""What a texture costs: a textured still against the same still untextured, in one run.

    python benchmarks/textures.py            # 15 pairs of renders per scene
    python benchmarks/textures.py --pairs 5  # a first look

Input: two stills, each once textured and once untextured with the very same triangles: the
example ``examples/11_textures.mdl`` (a 160 x 120 painting and a textured die in perspective,
Phong), where the untextured twin draws the painting's quad as a mesh in one colour and the
die in a constants colour (a constants name wins over the file's materials); and a 1024 x 1024
JPEG filling most of a 500 x 500 canvas, under a camera, against the same quad as a mesh.
Knows: that a still's cost is what a user waits for from a compiled script: loading its files
(decoding the image, building its mip levels), drawing, encoding and writing the PNG —
``moviola.render_program`` with an output folder; that the machine is shared, so textured and
untextured renders alternate (A B A B …) and the medians are compared.
Output: a table on stdout: the median ms of each, and the ratio textured / untextured.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

import moviola
from moviola.compiler import compile_source

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "11_textures.mdl"
PAINTING = "texture images/painting.png 140 190 1 360 190 1 360 355 1 140 355 1"


def quad_obj(folder: Path, name: str, corners: list[tuple[float, float, float]]) -> str:
    """An OBJ of the quad (0, 1, 2), (0, 2, 3), as ``texture`` draws it; its file name."""
    lines = [f"v {x:g} {y:g} {z:g}" for x, y, z in corners] + ["f 1 2 3", "f 1 3 4"]
    (folder / name).write_text("\n".join(lines) + "\n")
    return name


def example_pair(folder: Path) -> tuple[str, str, Path]:
    """Example 11, and its twin with the painting as a plain quad and the die in one colour."""
    textured = EXAMPLE.read_text(encoding="utf-8")
    assert PAINTING in textured, "the example's texture line moved: update PAINTING"
    corners = [(140.0, 190.0, 1.0), (360.0, 190.0, 1.0), (360.0, 355.0, 1.0),
               (140.0, 190.0 + 165.0, 1.0)]
    wall = quad_obj(folder, "painting_quad.obj", corners)
    plain = (textured.replace(PAINTING, f"mesh plaster :{folder / wall}")
             .replace("mesh :models/die.obj", "mesh plaster :models/die.obj"))
    return textured, plain, EXAMPLE.parent


def photo_pair(folder: Path) -> tuple[str, str, Path]:
    """A 1024 x 1024 JPEG of blurred noise (as detailed as a photo) on a tilted quad filling
    most of a 500 x 500 canvas."""
    rng = np.random.default_rng(1)
    pixels = rng.integers(0, 256, size=(64, 64, 3), dtype=np.uint8)
    Image.fromarray(pixels).resize((1024, 1024), Image.Resampling.BILINEAR).save(
        folder / "photo.jpg", quality=90)
    corners = [(20.0, 40.0, -150.0), (480.0, 40.0, -150.0), (480.0, 470.0, 50.0),
               (20.0, 470.0, 50.0)]
    head = "camera 250 250 700 250 250 0\nshading phong\n"
    text = " ".join(f"{c:g}" for p in corners for c in p)
    quad = quad_obj(folder, "photo_quad.obj", corners)
    return (head + f"texture photo.jpg {text}\nsave photo.png\n",
            head + f"constants grey 0.2 0.5 0.5 0.2 0.5 0.5 0.2 0.5 0.5\nmesh grey :{quad}\n"
            "save photo.png\n", folder)


def render_ms(source: str, folder: Path, out: Path) -> float:
    program = compile_source(source, str(folder / "bench.mdl"), script_dir=folder, cwd=folder,
                             allow_anywhere=True)
    started = time.perf_counter()
    moviola.render_program(program, out, workers=1)
    return 1000 * (time.perf_counter() - started)


def measure(textured: str, plain: str, folder: Path, pairs: int) -> tuple[float, float]:
    """Median ms of each, textured and untextured renders alternating."""
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch)
        render_ms(textured, folder, out)  # warm-up: imports, the parser's tables
        render_ms(plain, folder, out)
        a, b = [], []
        for _ in range(pairs):
            a.append(render_ms(textured, folder, out))
            b.append(render_ms(plain, folder, out))
    return statistics.median(a), statistics.median(b)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=15)
    pairs = parser.parse_args().pairs
    print(f"{'still':48} {'textured ms':>12} {'untextured ms':>14} {'ratio':>6}")
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        for name, make in (("examples/11_textures.mdl (500x400, Phong)", example_pair),
                           ("a 1024x1024 image on 500x500 (Phong, camera)", photo_pair)):
            textured, plain, where = make(folder)
            ms_textured, ms_plain = measure(textured, plain, where, pairs)
            print(f"{name:48} {ms_textured:12.1f} {ms_plain:14.1f} "
                  f"{ms_textured / ms_plain:6.2f}")


if __name__ == "__main__":
    main()
