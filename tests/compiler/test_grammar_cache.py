"""The built parser is cached between processes: a cached parser parses exactly as a new one,
and a cache that is corrupt, stale or unwritable never stops the compiler."""

from __future__ import annotations

from pathlib import Path

import pytest
from lark import Lark

from moviola.compiler import grammar

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted((ROOT / "examples").glob("*.mdl")) + sorted(
    (ROOT / "benchmarks" / "scenes").glob("*.mdl"))


@pytest.fixture(scope="module")
def text() -> str:
    return grammar.grammar_text()


def _cache_files(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.lark-cache"))


def test_a_cached_parser_parses_as_a_new_one(tmp_path: Path, text: str) -> None:
    grammar.cached_parser(text, [tmp_path])  # builds and saves
    assert len(_cache_files(tmp_path)) == 1
    loaded = grammar.cached_parser(text, [tmp_path])
    fresh = Lark(text, parser="lalr", lexer="contextual", maybe_placeholders=True)
    assert SCRIPTS
    for script in SCRIPTS:
        source = script.read_text()
        assert loaded.parse(source) == fresh.parse(source), script.name


def test_a_corrupt_cache_is_rebuilt(tmp_path: Path, text: str) -> None:
    grammar.cached_parser(text, [tmp_path])
    (cache,) = _cache_files(tmp_path)
    cache.write_bytes(b"not a parser")
    parser = grammar.cached_parser(text, [tmp_path])
    assert parser.parse("line 0 0 0 1 1 1\n") is not None
    assert cache.read_bytes() != b"not a parser"
    with open(cache, "rb") as fh:
        Lark.load(fh)


def test_another_grammar_gets_its_own_cache(tmp_path: Path, text: str) -> None:
    grammar.cached_parser(text, [tmp_path])
    grammar.cached_parser(text + "\n// changed\n", [tmp_path])
    assert len(_cache_files(tmp_path)) == 2


def test_an_unwritable_folder_falls_through_to_the_next(tmp_path: Path, text: str) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    second = tmp_path / "second"
    parser = grammar.cached_parser(text, [blocker / "cache", second])
    assert parser.parse("box 0 0 0 1 1 1\n") is not None
    assert len(_cache_files(second)) == 1


def test_no_usable_folder_still_gives_a_parser(tmp_path: Path, text: str) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    parser = grammar.cached_parser(text, [blocker / "cache"])
    assert parser.parse("sphere 0 0 0 10\n") is not None
    assert not any(p.suffix == ".lark-cache" for p in tmp_path.rglob("*"))


def test_the_cache_lives_beside_the_bytecode_or_in_the_user_cache(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    package, user = grammar.cache_dirs()
    assert package == Path(grammar.__file__).resolve().parent / "__pycache__"
    assert user == tmp_path / "moviola"
