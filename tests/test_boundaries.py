"""The program is the boundary: nothing that draws imports the compiler (or Lark)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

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


def _loads_lark(script: str) -> bool:
    """Whether compiling ``script`` (a file's text) in a fresh process loads Lark."""
    code = ("import sys\n"
            "from moviola.compiler import CompileError, compile_source\n"
            "try:\n"
            f"    compile_source({script!r}, 'f.mdl')\n"
            "except CompileError:\n"
            "    pass\n"
            "print('lark' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    return out.stdout.strip() == "True"


def test_a_plain_still_compiles_without_lark() -> None:
    """The fast path reads every line of a plain still: Lark is not even imported."""
    with open(ROOT / "examples" / "06_robot.mdl", encoding="utf-8") as fh:
        assert not _loads_lark(fh.read())


@pytest.mark.parametrize("script", ["/* a block comment */\nsphere 0 0 0 10\n",
                                    "sphere 0 0 0 10\nquit\n", "sphere 0 0\n"])
def test_an_unusual_line_loads_lark(script: str) -> None:
    assert _loads_lark(script)
