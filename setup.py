"""Build the compiled kernels: every ``src/moviola/**/_kernels/*.pyx`` becomes a C extension.

Ahead of time, by Cython and the platform's C compiler, so that a render loads machine code and
never waits for a JIT (project issue "First picture fast"; the measurements that decided it are
in ``benchmarks/README.md``). Everything else about the package is in ``pyproject.toml``.

The six kernels are translated by Cython and compiled by the C compiler in parallel, one job
per core (``cythonize``'s ``nthreads``, ``build_ext``'s ``parallel``): pip shows nothing while
they build, and on a 2-core machine the build is most of the first install (README).

Flags every kernel is built with, and why:
* ``-O3``: the fill loops are scalar; measured no slower than ``-O2``.
* ``-g0``: no debug information (Python's own flags ask for ``-g``): it does not change the
  code, and compiling the large C files Cython writes took a third longer with it.
* ``-ffp-contract=off``: no fused multiply-add, so every platform computes the same IEEE
  operations in the same order and pictures are bit-identical everywhere.
* no ``-ffast-math``: results are deterministic and equal to the slow twins in ``tests/naive.py``.
* OpenMP (``-fopenmp``) only for modules that ask for it with ``# distutils: extra_*`` lines.

The MDL parser is built here too (``build_py``): Lark's tables, pickled into the package's
``compiler/__pycache__`` where ``compiler/grammar.py`` looks first, so that the first render
after installing a wheel loads them instead of spending ~0.15 s building them. If that fails
(no Lark or NumPy at build time), the build goes on and the first render builds the parser. An
editable install (``pip install -e .``) skips it: its files are the sources', and the first
render builds the parser beside them.

``MOVIOLA_BOUNDSCHECK=1`` at build time turns Cython's bounds and wrap-around checks on: an
index outside an array then raises ``IndexError`` instead of writing memory. CI builds such a
copy and runs the hostile-geometry and fuzz tests against it (the kernels must clip before they
write; the checks prove they do).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from Cython.Build import cythonize
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

JOBS = os.cpu_count() or 1

_PARSER = """import sys
from pathlib import Path
from moviola.compiler import grammar
folder = Path(sys.argv[1])
grammar.cached_parser(grammar.grammar_text(), [folder])
for cache in folder.glob("*.lark-cache"):
    cache.chmod(0o644)  # shipped in the package: readable by every user, as .pyc files are
"""


class BuildPy(build_py):
    """The package's files, and the MDL parser built once into them."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return  # an editable install runs the sources: its first render builds the parser
        folder = Path(self.build_lib) / "moviola" / "compiler" / "__pycache__"
        env = {**os.environ, "PYTHONPATH": str(Path("src").resolve())}
        done = subprocess.run([sys.executable, "-c", _PARSER, str(folder)], env=env, check=False)
        if done.returncode != 0:
            print("warning: the MDL parser was not built now; the first render builds it",
                  file=sys.stderr)


class BuildExt(build_ext):
    """The extensions compiled at once, one per core, unless ``--parallel`` says otherwise."""

    def finalize_options(self) -> None:
        super().finalize_options()
        if not self.parallel:
            self.parallel = JOBS


def _extensions() -> list[Extension]:
    checked = os.environ.get("MOVIOLA_BOUNDSCHECK") == "1"
    modules = [
        Extension(
            ".".join(pyx.relative_to("src").with_suffix("").parts),
            [str(pyx)],
            extra_compile_args=["-O3", "-g0", "-ffp-contract=off"],
        )
        for pyx in sorted(Path("src").glob("moviola/**/_kernels/*.pyx"))
    ]
    return cythonize(
        modules,
        language_level=3,
        compiler_directives={
            "boundscheck": checked,
            "wraparound": checked,
            "initializedcheck": checked,
            "cdivision": True,  # C semantics of / and %: kernels only divide non-negative ints
            "embedsignature": True,
        },
        build_dir="build/cython-checked" if checked else "build/cython",
        nthreads=JOBS if JOBS > 1 else 0,
    )


setup(ext_modules=_extensions(), cmdclass={"build_py": BuildPy, "build_ext": BuildExt})
