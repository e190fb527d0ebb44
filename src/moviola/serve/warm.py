"""The warm-up of render processes: importing this module renders a tiny scene once.

Input: nothing.
Knows: that a render process is forked from the multiprocessing fork server, which imports
this module once when it starts (``set_forkserver_preload``): the compiler, the engine and
every compiled kernel are then loaded and have run once in the fork server, and each render
process starts with them already in memory instead of importing and running them cold
(measured: its first robot render then costs what the hundredth does, where a fresh
interpreter spends about 0.9 s importing and on its first call).
Output: none; the import's side effect is the point (and it is harmless anywhere else).
"""

from __future__ import annotations

from pathlib import Path

from moviola import engine
from moviola.compiler import compile_source
from moviola.output import images
from moviola.serve import worker  # noqa: F401  (the render process's body, loaded once here)
from moviola.settings import RenderSettings

_SCENE = """screen 16 16
sphere 0 0 0 10
box 0 0 0 10 10 10
torus 0 0 0 2 8
line 0 0 0 10 10 10
circle 0 0 0 5
"""


def _warm_up() -> None:
    settings = RenderSettings(write_files=False, quiet=True, workers=1)
    for shading in ("wireframe", "flat", "gouraud", "phong"):
        program = compile_source(f"shading {shading}\n{_SCENE}", "<warm-up>", cwd=Path("/"))
        for frame in engine.frames(program, settings):
            images.encode_png(frame.image)


_warm_up()
