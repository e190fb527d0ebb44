"""The program is the boundary: nothing that draws imports the compiler (or Lark)."""

from __future__ import annotations

import subprocess
import sys

import pytest

DRAWING_MODULES = ["moviola.program", "moviola.render.rasterizer", "moviola.interpreter",
                   "moviola.engine", "moviola.images", "moviola.scene", "moviola.output"]


@pytest.mark.parametrize("module", DRAWING_MODULES)
def test_drawing_side_never_loads_the_compiler(module: str) -> None:
    code = (f"import sys, {module}\n"
            "loaded = sorted(m for m in sys.modules if m == 'lark' or m.startswith('lark.')\n"
            "                or m.startswith('moviola.compiler'))\n"
            "print(','.join(loaded))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "", f"{module} loads {out.stdout.strip()}"
