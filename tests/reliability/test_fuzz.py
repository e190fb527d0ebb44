"""Fuzzing the whole pipeline: mutated scripts are compiled AND rendered (small, steps 8).

Every outcome is a rendering or a ``CompileError`` whose errors point at ``file:line:col``;
never another exception. ``tests/compiler/test_mdl_fuzz.py`` fuzzes the compiler alone; the long
run is ``python benchmarks/fuzz.py --cases N --seconds S``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from reliability.mutations import SEEDS, check_pipeline, fuzz_folder, scripts


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    folder = fuzz_folder(tmp_path_factory.mktemp("fuzz"))
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(folder)  # whatever a mutant writes lands here, not in the checkout
        yield folder


@pytest.mark.parametrize("index", range(len(SEEDS)))
def test_every_seed_is_handled(folder: Path, index: int) -> None:
    check_pipeline(SEEDS[index], folder)


def test_the_own_seeds_render(folder: Path) -> None:
    assert check_pipeline(SEEDS[0], folder) and check_pipeline(SEEDS[1], folder)


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=scripts())
def test_mutated_scripts_render_or_point_at_the_error(folder: Path, data: bytes) -> None:
    check_pipeline(data, folder)


@pytest.mark.parametrize("data", [
    b"",
    b"\n\n\n",
    b"// only a comment",
    b"\xef\xbb\xbfsphere 10 10 0 5",  # a UTF-8 byte-order mark
    b"sphere 10 10 0 5\n\xff\xfe box 1 2 3 4 5 6",  # not UTF-8 on line 2
    b"sphere 10 10 0 5 \xc3",  # a truncated UTF-8 sequence at the end
    b"// " + b"x" * 1_000_000 + b"\nsphere 10 10 0 5",  # a 1 MB comment line
    b"sphere 10 10 0 " + b"5" * 1_000_000,  # a 1 MB number
    b"box " + b"1 " * 500_000,  # a 1 MB line of numbers
    b"push " * 20_000 + b"sphere 10 10 0 5" + b" pop" * 20_000,  # deep nesting
    b"push\n" * 20_000 + b"pop\n" * 20_001,  # one pop too many, 40k lines down
    b"scale 1e300 1e300 1e300 " * 4 + b"sphere 10 10 0 5 line 0 0 0 1 1 1",
    b"sphere nan 0 0 5 box inf 1 2 3 4 5 circle 1 1 1 1e309",
    b"frames 3 vary k 0 2 0 1e308 scale 1e308 1e308 1e308 k sphere 10 10 0 5",
    b"\x00" * 1000,
], ids=["empty", "newlines", "comment", "bom", "not-utf8", "truncated-utf8", "1mb-comment",
        "1mb-number", "1mb-numbers", "deep-nesting", "deep-pop", "huge-scale", "nan-inf",
        "knob-overflow", "nul-bytes"])
def test_hostile_files(folder: Path, data: bytes) -> None:
    check_pipeline(data, folder)
