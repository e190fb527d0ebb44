"""The hostile-input catalogue (``hostile.py``) through the ``moviola`` command, in this
process: every case handled (a documented exit code, a clear error, no traceback, nothing
half-written, nothing outside the output folder). The nightly ``python benchmarks/fuzz.py``
runs the same cases, and the slow ones, as processes with a memory limit and a timeout."""

from __future__ import annotations

from pathlib import Path

import pytest

from reliability.hostile import SLOW, check, every_case


def test_every_hostile_input_is_handled(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                        ) -> None:
    monkeypatch.chdir(tmp_path)
    cases = every_case(tmp_path)
    assert len(cases) > 40
    failures = {}
    for name, case in cases.items():
        if name in SLOW:
            continue
        try:
            check(case, tmp_path)
        except AssertionError as failure:
            failures[name] = str(failure)[:500]
    assert failures == {}


def test_outside_stays_untouched_in_the_escape_cases(tmp_path: Path) -> None:
    cases = every_case(tmp_path)
    for name, case in cases.items():
        if name.startswith("escapes/"):
            check(case, tmp_path)
    assert list((tmp_path / "escapes" / "outside").iterdir()) == []
