"""The program is the boundary: nothing that draws imports the compiler; and nothing at run
time imports Lark (the parser's slow twin in the tests)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

DRAWING_MODULES = ["moviola.program", "moviola.render.rasterizer", "moviola.interpreter",
                   "moviola.engine", "moviola.output.images", "moviola.scene",
                   "moviola.output.writer", "moviola.render.views", "moviola.teach.picking"]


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


@pytest.mark.parametrize("script", ["examples/06_robot.mdl", "/* a block comment */\n"
                                    "sphere 0 0 0 10\n", "sphere 0 0 0 10\nquit\n",
                                    "sphere 0 0\n", "mesh :a.obj\ntexture 1 k\nsphre 1 2"])
def test_the_compiler_never_loads_lark(script: str) -> None:
    """The parser is the compiler's own; Lark is the tests' slow twin of it only."""
    if script.endswith(".mdl"):
        script = (ROOT / script).read_text(encoding="utf-8")
    assert not _loads_lark(script)


def _loaded_after(code: str, prefixes: tuple[str, ...]) -> list[str]:
    """The modules starting with ``prefixes`` that a fresh process has loaded after ``code``."""
    probe = (f"{code}\nimport sys\n"
             f"print(','.join(sorted(m for m in sys.modules if m.startswith({prefixes!r}))))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True, timeout=120)
    return [m for m in out.stdout.strip().split(",") if m]


def test_the_command_loads_numpy_only_once_it_runs() -> None:
    """``moviola.process.run`` asks OpenBLAS for one thread before NumPy loads: importing the
    command's module must not load NumPy (it did once, and a still burnt ~0.1 s of CPU on
    OpenBLAS's threads)."""
    assert _loaded_after("import moviola.cli", ("numpy",)) == []


def test_a_rasterized_still_loads_neither_ray_tracer_nor_server() -> None:
    script = ROOT / "examples" / "06_robot.mdl"
    code = ("import sys, tempfile\nfrom moviola import cli\n"
            f"sys.argv = ['moviola', 'render', {str(script)!r}, '--quiet', '-o', "
            "tempfile.mkdtemp()]\ncli.main(sys.argv[1:])")
    # the serve subcommand's flags (moviola.serve.command, .limits) are part of the parser
    web = ("moviola.serve.app", "moviola.serve.session", "moviola.serve.pool", "starlette")
    assert _loaded_after(code, ("moviola.raytrace", "secrets", "lark", *web)) == []
