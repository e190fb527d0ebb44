"""Moviola: compile MDL scripts and render them with a fast software rasterizer.

    >>> import moviola
    >>> result = moviola.render_source("sphere 250 250 0 100")
    >>> result.image.shape
    (500, 500, 3)

The names below load lazily, so ``import moviola`` (and the CLI's start-up) stays fast.
"""

from __future__ import annotations

__version__ = "0.1.0"

_EXPORTS = {
    "compile_file": "moviola.compiler",
    "compile_source": "moviola.compiler",
    "render_file": "moviola.api",
    "render_source": "moviola.api",
    "render_program": "moviola.api",
    "Rendering": "moviola.api",
    "CompileError": "moviola.diagnostics",
    "MoviolaError": "moviola.errors",
    "RenderError": "moviola.errors",
    "RenderSettings": "moviola.settings",
    "Scene": "moviola.scene",
}

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> object:
    if name in _EXPORTS:
        import importlib  # here: the command's start-up imports nothing it need not

        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'moviola' has no attribute {name!r}")
