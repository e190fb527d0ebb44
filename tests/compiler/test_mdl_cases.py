"""Each ``cases/*.mdl`` carries its expected diagnostics in comments at its end:
``// error: LINE:COL substring``, ``// warning: LINE:COL substring`` or ``// ok``.
Errors and warnings must match exactly (no more, no fewer): a case that stops at an error
cannot hide a warning it means to check, nor a warning appear that no case states."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from moviola.compiler import CompileError, compile_file
from moviola.diagnostics import Diagnostic, Severity

CASES = sorted((Path(__file__).parent / "cases").glob("*.mdl"))
EXPECT = re.compile(r"//\s*(error|warning):\s*(\d+):(\d+)\s+(.*)$")


def expectations(text: str) -> list[tuple[Severity, int, int, str]]:
    found = []
    for line in text.splitlines():
        m = EXPECT.search(line)
        if m:
            found.append((Severity(m.group(1)), int(m.group(2)), int(m.group(3)),
                          m.group(4).strip()))
    return found


def diagnostics_of(path: Path) -> list[Diagnostic]:
    try:
        return list(compile_file(path, cwd=path.parent).warnings)
    except CompileError as err:
        return err.diagnostics


def matches(diag: Diagnostic, sev: Severity, line: int, col: int, text: str) -> bool:
    return (diag.severity is sev and diag.span is not None and diag.span.line == line
            and diag.span.col == col and text in diag.message + " " + (diag.hint or ""))


def test_there_are_many_cases() -> None:
    assert len(CASES) >= 40


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_case(path: Path) -> None:
    text = path.read_text()
    expected = expectations(text)
    assert expected or "// ok" in text, "a case must state what it expects"
    diags = diagnostics_of(path)
    for sev, line, col, needle in expected:
        assert any(matches(d, sev, line, col, needle) for d in diags), (
            f"missing {sev.value} {line}:{col} {needle!r}; got:\n"
            + "\n".join(f"  {d.severity.value} {d.span and d.span.location()} {d.message}"
                        for d in diags))
    for sev in (Severity.ERROR, Severity.WARNING):
        got = [d for d in diags if d.severity is sev]
        assert len(got) == sum(e[0] is sev for e in expected), [d.message for d in got]
