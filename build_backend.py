"""The build backend: setuptools', with the MDL parser's packages only where they are used.

A wheel ships the MDL parser prebuilt (``setup.py``'s ``build_py``), which needs Lark and NumPy
at build time; an editable install (``pip install -e .``) does not (its first render builds
the parser beside the sources), so it is spared installing them into pip's build
environment: a few seconds of the first install.
"""

from __future__ import annotations

from setuptools import build_meta
from setuptools.build_meta import *  # noqa: F403  (every hook, as setuptools gives it)

PARSER_BUILD = ["lark==1.3.1", "numpy==2.4.6"]  # as in pyproject.toml's dependencies


def get_requires_for_build_wheel(config_settings: dict[str, object] | None = None) -> list[str]:
    return [*build_meta.get_requires_for_build_wheel(config_settings), *PARSER_BUILD]
