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

``MOVIOLA_BOUNDSCHECK=1`` at build time turns Cython's bounds and wrap-around checks on: an
index outside an array then raises ``IndexError`` instead of writing memory. CI builds such a
copy and runs the hostile-geometry and fuzz tests against it (the kernels must clip before they
write; the checks prove they do).
"""

from __future__ import annotations

import os
from pathlib import Path

from Cython.Build import cythonize
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

JOBS = os.cpu_count() or 1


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


setup(ext_modules=_extensions(), cmdclass={"build_ext": BuildExt})
