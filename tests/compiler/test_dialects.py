"""A class's bulk run: the dialect corpus (``dialects/``, written by ``dialects/make.py``) under
``--skip-unknown``. Every script there is an error without the flag; with it, every script
whose habits a lenient run survives (MDL.md's leniency) renders its first frame, and the
share that renders is printed (``pytest -s``) and at least 90%."""

from __future__ import annotations

from pathlib import Path

import pytest

from compiler.dialects.make import FATAL
from moviola.api import render_source
from moviola.compiler import CompileError, compile_source

SCRIPTS = sorted((Path(__file__).parent / "dialects").glob("*.mdl"))


def _habits(text: str) -> list[str]:
    header = text.splitlines()[0]
    assert header.startswith("// habits: ")
    return header.removeprefix("// habits: ").split(", ")


def _renders(text: str, name: str) -> bool:
    try:
        rendering = render_source(text, filename=name, skip_unknown=True, frame=0,
                                  size=(40, 40))
    except CompileError:
        return False
    return len(rendering.frames) == 1 and rendering.frames[0].shape == (40, 40, 3)


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.stem)
def test_a_dialect_is_an_error_without_the_flag(path: Path) -> None:
    with pytest.raises(CompileError):
        compile_source(path.read_text(), path.name)


def test_the_share_that_renders_under_skip_unknown() -> None:
    assert len(SCRIPTS) == 100
    rendered = []
    for path in SCRIPTS:
        text = path.read_text()
        survivable = not set(_habits(text)) & set(FATAL)
        ok = _renders(text, path.name)
        assert ok == survivable, path.name  # the survivable ones render, the others do not
        rendered.append(ok)
    share = sum(rendered) / len(rendered)
    print(f"\ndialect corpus under --skip-unknown: {sum(rendered)} of {len(rendered)} render "
          f"({share:.0%})")
    assert share >= 0.9
